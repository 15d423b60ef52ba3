#include "eyeinhand/io/json_util.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

using json = nlohmann::json;

namespace {

// Builds the DOM like nlohmann's own SAX DOM parser, and also tracks the field path of the value
// being parsed so that errors (overflowing numbers, duplicate keys) can name it, and the byte offset
// of a syntax error so that it can be reported as line and column.
class TrackingDomBuilder {
 public:
  TrackingDomBuilder(json* root, std::string file, const JsonArrayStream* stream)
      : root_(root), file_(std::move(file)), stream_(stream) {}

  bool null() { return Value(nullptr); }
  bool boolean(bool v) { return Value(v); }
  bool number_integer(json::number_integer_t v) { return Value(v); }
  bool number_unsigned(nlohmann::json::number_unsigned_t v) { return Value(v); }
  bool number_float(json::number_float_t v, const json::string_t&) { return Value(v); }
  bool string(json::string_t& v) { return Value(v); }
  bool binary(json::binary_t& v) { return Value(std::move(v)); }

  bool start_object(std::size_t) {
    if (!EnterContainer()) return false;
    json* j = Insert(json::value_t::object);
    frames_.push_back({j, false, 0, "", {}});
    return true;
  }
  bool key(json::string_t& k) {
    Frame& f = frames_.back();
    f.key = k;
    if (!f.keys.insert(k).second) {
      error_path_ = Path();
      error_ = "duplicate key";
      return false;
    }
    return true;
  }
  bool end_object() { return EndContainer(); }
  bool start_array(std::size_t) {
    if (!EnterContainer()) return false;
    json* j = Insert(json::value_t::array);
    frames_.push_back({j, true, 0, "", {}});
    return true;
  }
  bool end_array() { return EndContainer(); }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const json::exception& ex) {
    error_offset_ = position;
    error_path_ = Path();
    if (ex.id == 406) {  // out_of_range.406: number overflow
      error_ = "number " + last_token + " is out of range (not finite)";
      overflow_ = true;
    } else {
      std::string what = ex.what();
      // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..."
      const auto colon = what.find(": ");
      if (what.rfind("[json.exception.", 0) == 0 && colon != std::string::npos) {
        what = what.substr(colon + 2);
      }
      error_ = what;
    }
    return false;
  }

  const std::string& error() const { return error_; }
  const std::string& error_path() const { return error_path_; }
  std::size_t error_offset() const { return error_offset_; }
  bool is_syntax_error() const { return !overflow_ && error_offset_ != kNoOffset; }

 private:
  static constexpr std::size_t kNoOffset = std::numeric_limits<std::size_t>::max();
  struct Frame {
    json* value;
    bool is_array;
    std::size_t index;  // of the element being parsed (arrays)
    std::string key;    // of the member being parsed (objects)
    std::set<std::string> keys;
  };

  template <typename V>
  bool Value(V&& v) {
    Insert(std::forward<V>(v));
    Stream();
    Advance();
    return true;
  }

  template <typename V>
  json* Insert(V&& v) {
    if (frames_.empty()) {
      *root_ = json(std::forward<V>(v));
      return root_;
    }
    Frame& f = frames_.back();
    if (f.is_array) {
      f.value->push_back(json(std::forward<V>(v)));
      return &f.value->back();
    }
    json& slot = (*f.value)[f.key];
    slot = json(std::forward<V>(v));
    return &slot;
  }

  bool EnterContainer() {
    if (static_cast<int>(frames_.size()) < kMaxJsonDepth) return true;
    error_path_ = Path();
    error_ = "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels";
    return false;
  }

  bool EndContainer() {
    frames_.pop_back();
    Stream();
    Advance();
    return true;
  }

  // Hands the element just completed to the stream when its array is at the stream's path, and
  // drops it from the document.
  void Stream() {
    if (stream_ == nullptr || frames_.size() != stream_->path.size() + 1 || !frames_.back().is_array) return;
    outer_.clear();
    for (std::size_t j = 0; j < stream_->path.size(); ++j) {
      const Frame& f = frames_[j];
      if (stream_->path[j] == "*") {
        if (!f.is_array) return;
        outer_.push_back(f.index);
      } else if (f.is_array || f.key != stream_->path[j]) {
        return;
      }
    }
    json::array_t& array = frames_.back().value->get_ref<json::array_t&>();
    stream_->element(JsonField(array.back(), file_, Path()), outer_);
    array.pop_back();
  }

  void Advance() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
  }

  std::string Path() const {
    std::string path;
    for (const Frame& f : frames_) {
      if (f.is_array) {
        path += "[" + std::to_string(f.index) + "]";
      } else {
        if (!path.empty()) path += ".";
        path += f.key;
      }
    }
    return path;
  }

  json* root_;
  std::string file_;
  const JsonArrayStream* stream_;
  std::vector<std::size_t> outer_;
  std::vector<Frame> frames_;
  std::string error_;
  std::string error_path_;
  std::size_t error_offset_ = kNoOffset;
  bool overflow_ = false;
};

std::string FormatNumber(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

}  // namespace

void LineAndColumn(std::string_view text, std::size_t offset, int* line, int* column) {
  offset = std::min(offset, text.size());
  int l = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++l;
      line_start = i + 1;
    }
  }
  *line = l;
  *column = static_cast<int>(offset - line_start) + 1;
}

std::string FieldMessage(const std::string& file, const std::string& path,
                         const std::string& condition) {
  if (path.empty()) return file + ": top level: " + condition;
  return file + ": field '" + path + "': " + condition;
}

namespace {

// Parses [first, last) into a document; `locate(offset)` gives the line and column
// of a byte offset for a syntax error.
template <typename Iterator, typename Locate>
json Parse(Iterator first, Iterator last, const std::string& file, const JsonArrayStream* stream,
           const Locate& locate) {
  json root;
  TrackingDomBuilder builder(&root, file, stream);
  bool ok = false;
  try {
    ok = json::sax_parse(first, last, &builder);
  } catch (const json::exception& e) {
    throw InputError(file + ": malformed JSON: " + e.what());
  }
  if (ok) return root;
  if (builder.is_syntax_error()) {
    // nlohmann reports the offset of the last character read (one past the offending one).
    const std::size_t offset = builder.error_offset() > 0 ? builder.error_offset() - 1 : 0;
    int line = 0, column = 0;
    locate(offset, &line, &column);
    throw InputError(file + ": malformed JSON at line " + std::to_string(line) + ", column " +
                     std::to_string(column) + ": " + builder.error());
  }
  throw InputError(FieldMessage(file, builder.error_path(), builder.error()));
}

std::string TooLarge(const std::string& file) {
  return file + ": larger than the limit of " + std::to_string(kMaxJsonFileBytes >> 20) + " MiB";
}

// A file read in blocks as a sequence of bytes that ends early at a NUL byte, past the size limit
// or at a read error (which `stop` then names), and that knows the line and column of the bytes
// just read.
class BlockReader {
 public:
  enum class Stop { kNone, kNul, kTooLarge, kReadError };

  explicit BlockReader(std::istream* in) : in_(in) {}

  // The current byte; false at the end (or at a stop).
  bool Fill() {
    if (pos_ < len_) return true;
    if (stop_ != Stop::kNone || eof_) return false;
    in_->read(buf_, sizeof buf_);
    len_ = static_cast<std::size_t>(in_->gcount());
    pos_ = 0;
    if (len_ == 0) {
      eof_ = true;
      if (in_->bad()) stop_ = Stop::kReadError;
      return false;
    }
    return true;
  }
  bool AtEnd() {
    if (!Fill()) return true;
    if (buf_[pos_] == '\0') {
      stop_ = Stop::kNul;
      len_ = pos_;
      return true;
    }
    if (offset_ >= kMaxJsonFileBytes) {
      stop_ = Stop::kTooLarge;
      len_ = pos_;
      return true;
    }
    return false;
  }
  const char& Current() const { return buf_[pos_]; }
  void Advance() {
    if (buf_[pos_] == '\n') newlines_[num_newlines_++ % kKept] = offset_;
    ++pos_;
    ++offset_;
  }
  Stop stop() const { return stop_; }
  std::size_t offset() const { return offset_; }

  // Line and column of an offset among the last bytes read (the parser looks back at most a few).
  void Locate(std::size_t offset, int* line, int* column) const {
    std::size_t lines = num_newlines_, line_start = 0;
    for (std::size_t k = 0; k < std::min(num_newlines_, kKept); ++k) {
      const std::size_t nl = newlines_[(num_newlines_ - 1 - k) % kKept];
      if (nl < offset) {
        line_start = nl + 1;
        break;
      }
      --lines;
    }
    *line = static_cast<int>(lines) + 1;
    *column = static_cast<int>(offset - line_start) + 1;
  }

 private:
  static constexpr std::size_t kKept = 16;  // newline offsets kept
  std::istream* in_;
  char buf_[1 << 16];
  std::size_t pos_ = 0, len_ = 0, offset_ = 0, num_newlines_ = 0;
  std::size_t newlines_[kKept] = {};
  bool eof_ = false;
  Stop stop_ = Stop::kNone;
};

// An input iterator over a BlockReader (nlohmann reads with *it and ++it until it equals the end).
class BlockIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  explicit BlockIterator(BlockReader* reader = nullptr) : reader_(reader) {}
  reference operator*() const { return reader_->Current(); }
  BlockIterator& operator++() {
    reader_->Advance();
    return *this;
  }
  bool operator==(const BlockIterator& other) const { return AtEnd() == other.AtEnd(); }
  bool operator!=(const BlockIterator& other) const { return !(*this == other); }

 private:
  bool AtEnd() const { return reader_ == nullptr || reader_->AtEnd(); }
  BlockReader* reader_;
};

JsonDocument ReadFile(const std::string& path, const JsonArrayStream* stream) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": cannot open (is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw InputError(path + ": cannot open (" + (err ? std::strerror(err) : "unknown error") + ")");
  }
  // Never more than the limit, whatever the file claims or is (/dev/zero): the reader stops there.
  BlockReader reader(&in);
  std::optional<InputError> parse_error;
  json root;
  try {
    root = Parse(BlockIterator(&reader), BlockIterator(), path, stream,
                 [&](std::size_t offset, int* line, int* column) { reader.Locate(offset, line, column); });
  } catch (const InputError& e) {
    parse_error = e;
  }
  // A stop explains the parse error it causes (the text seemed to end there).
  switch (reader.stop()) {
    case BlockReader::Stop::kNul: {
      int line = 0, column = 0;
      reader.Locate(reader.offset(), &line, &column);
      throw InputError(path + ": NUL byte at line " + std::to_string(line) + ", column " + std::to_string(column));
    }
    case BlockReader::Stop::kTooLarge:
      throw InputError(TooLarge(path));
    case BlockReader::Stop::kReadError:
      throw InputError(path + ": cannot read");
    case BlockReader::Stop::kNone:
      break;
  }
  if (parse_error) throw *parse_error;
  return {path, std::move(root)};
}

}  // namespace

json ParseJsonText(std::string_view text, const std::string& file) {
  if (text.size() > kMaxJsonFileBytes) throw InputError(TooLarge(file));
  // nlohmann stops at a NUL byte as if the text ended there: refuse it instead of ignoring the rest.
  if (const auto nul = text.find('\0'); nul != std::string_view::npos) {
    int line = 0, column = 0;
    LineAndColumn(text, nul, &line, &column);
    throw InputError(file + ": NUL byte at line " + std::to_string(line) + ", column " + std::to_string(column));
  }
  return Parse(text.begin(), text.end(), file, nullptr,
               [&](std::size_t offset, int* line, int* column) { LineAndColumn(text, offset, line, column); });
}

JsonDocument ReadJsonFile(const std::string& path) { return ReadFile(path, nullptr); }

JsonDocument ReadJsonFile(const std::string& path, const JsonArrayStream& stream) { return ReadFile(path, &stream); }

JsonField::JsonField(const nlohmann::json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

std::string JsonField::Describe() const {
  return path_.empty() ? std::string("top level") : "'" + path_ + "'";
}

void JsonField::Fail(const std::string& condition) const {
  throw InputError(FieldMessage(file_, path_, condition));
}

const JsonField& JsonField::RequireObject() const {
  if (!value_->is_object()) Fail("expected an object");
  return *this;
}

const JsonField& JsonField::RequireArray() const {
  if (!value_->is_array()) Fail("expected an array");
  return *this;
}

std::string JsonField::ChildPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string JsonField::ChildPath(std::size_t index) const {
  return path_ + "[" + std::to_string(index) + "]";
}

bool JsonField::Has(std::string_view key) const {
  return value_->is_object() && value_->contains(key);
}

JsonField JsonField::operator[](std::string_view key) const {
  RequireObject();
  const auto it = value_->find(key);
  if (it == value_->end()) Fail("missing '" + std::string(key) + "'");
  return JsonField(*it, file_, ChildPath(key));
}

std::optional<JsonField> JsonField::Find(std::string_view key) const {
  RequireObject();
  const auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonField(*it, file_, ChildPath(key));
}

std::vector<std::string> JsonField::Keys() const {
  RequireObject();
  std::vector<std::string> keys;
  for (auto it = value_->begin(); it != value_->end(); ++it) keys.push_back(it.key());
  return keys;
}

namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Levenshtein distance, with underscores and case ignored ("k_2" ~ "k2", "K1" ~ "k1").
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string Squash(std::string_view s) {
  std::string out;
  for (char c : Lower(s))
    if (c != '_' && c != '-' && c != ' ') out += c;
  return out;
}

}  // namespace

std::string NearestKey(std::string_view key, const std::vector<std::string>& known) {
  if (key.size() > 256) return "";
  const std::string k = Squash(key);
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& cand : known) {
    const std::size_t d = EditDistance(k, Squash(cand));
    if (d < best_d) {
      best_d = d;
      best = cand;
    }
  }
  // Close enough to be a typo: at most a third of the key's length (and at least 1 edit allowed).
  if (best.empty() || best_d > std::max<std::size_t>(1, k.size() / 3)) return "";
  return best;
}

const JsonField& JsonField::AllowOnly(std::initializer_list<std::string_view> known,
                                      std::string_view what) const {
  std::vector<std::string> v(known.begin(), known.end());
  return AllowOnly(v, what);
}

const JsonField& JsonField::AllowOnly(const std::vector<std::string>& known, std::string_view what) const {
  RequireObject();
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    const std::string& key = it.key();
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string printable;
    for (char c : key.substr(0, 64)) printable += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
    if (key.size() > 64) printable += "...";
    std::string message = "unknown key '" + printable + "' in " + std::string(what);
    const std::string nearest = NearestKey(key, known);
    if (!nearest.empty()) message += " (did you mean '" + nearest + "'?)";
    Fail(message);
  }
  return *this;
}

std::size_t JsonField::Size() const {
  RequireArray();
  return value_->size();
}

JsonField JsonField::operator[](std::size_t index) const {
  if (index >= Size()) {
    Fail("expected at least " + std::to_string(index + 1) + " elements, got " +
         std::to_string(Size()));
  }
  return JsonField((*value_)[index], file_, ChildPath(index));
}

double JsonField::Number() const {
  if (!value_->is_number()) Fail("expected a finite number");
  const double x = value_->get<double>();
  if (!std::isfinite(x)) Fail("expected a finite number");
  return x;
}

int JsonField::Int() const {
  if (!value_->is_number()) Fail("expected an integer");
  if (value_->is_number_integer()) {
    if (value_->is_number_unsigned()) {
      const auto u = value_->get<nlohmann::json::number_unsigned_t>();
      if (u > static_cast<nlohmann::json::number_unsigned_t>(std::numeric_limits<int>::max())) {
        Fail("integer out of range");
      }
      return static_cast<int>(u);
    }
    const auto i = value_->get<nlohmann::json::number_integer_t>();
    if (i > std::numeric_limits<int>::max() || i < std::numeric_limits<int>::min()) {
      Fail("integer out of range");
    }
    return static_cast<int>(i);
  }
  const double x = value_->get<double>();
  if (!std::isfinite(x) || x != std::floor(x)) Fail("expected an integer, got " + FormatNumber(x));
  if (x > std::numeric_limits<int>::max() || x < std::numeric_limits<int>::min()) {
    Fail("integer out of range");
  }
  return static_cast<int>(x);
}

bool JsonField::Bool() const {
  if (!value_->is_boolean()) Fail("expected true or false");
  return value_->get<bool>();
}

std::string JsonField::String() const {
  if (!value_->is_string()) Fail("expected a string");
  return value_->get<std::string>();
}

std::string JsonField::NonEmptyString() const {
  std::string s = String();
  if (s.empty()) Fail("expected a non-empty string");
  return s;
}

void JsonField::ReadNumbers(int n, double* out) const {
  const std::string expected = "expected " + std::to_string(n) + " finite numbers";
  if (!value_->is_array()) Fail(expected);
  if (static_cast<int>(value_->size()) != n) {
    Fail(expected + ", got " + std::to_string(value_->size()) + " elements");
  }
  for (int i = 0; i < n; ++i) {
    const nlohmann::json& e = (*value_)[static_cast<std::size_t>(i)];
    if (!e.is_number()) Fail(expected + " (element " + std::to_string(i) + " is " + e.type_name() + ")");
    const double x = e.get<double>();
    if (!std::isfinite(x)) Fail(expected);
    out[i] = x;
  }
}

std::vector<double> JsonField::Numbers(std::size_t min_size) const {
  if (!value_->is_array()) Fail("expected an array of finite numbers");
  if (value_->size() < min_size) {
    Fail("expected at least " + std::to_string(min_size) + " finite numbers, got " +
         std::to_string(value_->size()));
  }
  std::vector<double> v(value_->size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = JsonField((*value_)[i], file_, ChildPath(i)).Number();
  return v;
}

Eigen::MatrixXd JsonField::Matrix(int rows, int cols) const {
  const std::string expected = "expected a " + std::to_string(rows) + "x" + std::to_string(cols) +
                               " matrix of finite numbers (row-major)";
  if (!value_->is_array()) Fail(expected);
  Eigen::MatrixXd m(rows, cols);
  auto number = [&](const nlohmann::json& e) {
    if (!e.is_number()) Fail(expected);
    const double x = e.get<double>();
    if (!std::isfinite(x)) Fail(expected);
    return x;
  };
  if (static_cast<int>(value_->size()) == rows * cols &&
      (value_->empty() || !(*value_)[0].is_array())) {
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) m(r, c) = number((*value_)[static_cast<std::size_t>(r * cols + c)]);
    return m;
  }
  if (static_cast<int>(value_->size()) != rows) Fail(expected);
  for (int r = 0; r < rows; ++r) {
    const nlohmann::json& row = (*value_)[static_cast<std::size_t>(r)];
    if (!row.is_array() || static_cast<int>(row.size()) != cols) Fail(expected);
    for (int c = 0; c < cols; ++c) m(r, c) = number(row[static_cast<std::size_t>(c)]);
  }
  return m;
}

Eigen::Matrix3d RotationFromJson(const JsonField& field) {
  const Eigen::Matrix3d r = field.Matrix(3, 3);
  if (!IsRigid(r, kRotationTolerance))
    field.Fail("the rotation block is not orthonormal with determinant +1 (to 1e-4)");
  return ProjectToSO3(r);
}

Rigid3 RigidFromJson(const JsonField& field) {
  const Eigen::MatrixXd m = field.Matrix(4, 4);
  if (std::abs(m(3, 0)) > 1e-9 || std::abs(m(3, 1)) > 1e-9 || std::abs(m(3, 2)) > 1e-9 ||
      std::abs(m(3, 3) - 1.0) > 1e-9)
    field.Fail("the last row of a 4x4 rigid transform must be 0 0 0 1");
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if (!IsRigid(r, kRotationTolerance))
    field.Fail("the rotation block is not orthonormal with determinant +1 (to 1e-4)");
  return Rigid3(ProjectToSO3(r), m.topRightCorner<3, 1>());
}

nlohmann::json JsonNumber(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

nlohmann::json JsonArray(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(JsonNumber(v[i]));
  return a;
}

nlohmann::json JsonMatrix(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) a.push_back(JsonArray(m.row(r).transpose()));
  return a;
}

}  // namespace eyeinhand
