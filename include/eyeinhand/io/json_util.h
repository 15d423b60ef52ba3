// Reading user JSON files with one-line errors that name the file and the field.
//
// Every user file (OBS.json, CAMERA.json, robot and hand-eye files, ...) is read through these
// helpers, so all commands report bad input the same way (docs/formats.md, "Errors"):
//
//   FILE: cannot open (No such file or directory)
//   FILE: malformed JSON at line L, column C: syntax error while parsing value - unexpected ','
//   FILE: field 'views[0].points[3].object[2]': number 1e400 is out of range (not finite)
//   FILE: field 'image_size': duplicate key
//   FILE: field 'views[2].points[7].image': expected 2 finite numbers
//   FILE: field 'views[1]': missing 'points'
//
// All of them are eyeinhand::InputError (util/error.h); the CLI prints the message on one line and
// exits with code 2. Field paths use '.' for object members and '[i]' for array elements, counted
// from 0; the document itself is "top level".
//
// Usage:
//   const JsonDocument doc = ReadJsonFile(path);
//   const JsonField root = doc.Root();                       // or JsonField(json, file)
//   const Eigen::Vector2d size = root["image_size"].Vector<2>();
//   for (size_t i = 0; i < root["views"].Size(); ++i) { JsonField v = root["views"][i]; ... }
//   if (auto name = v.Find("name")) label = name->String();
//
// JSON has no NaN or Inf literal; a number that overflows a double (1e400) is rejected while
// parsing, with its field path. Strings, booleans and null are never accepted as numbers.
#pragma once

#include <Eigen/Core>

#include "eyeinhand/geometry/rigid3.h"
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace eyeinhand {

// A parsed JSON file. `file` is the name used in messages (the path as the user gave it).
struct JsonDocument {
  std::string file;
  nlohmann::json json;
};

// Limits of every JSON input (checked before the text or the document is allocated beyond them).
constexpr std::size_t kMaxJsonFileBytes = std::size_t{256} << 20;  // 256 MiB
constexpr int kMaxJsonDepth = 64;                                  // nested arrays/objects

// Reads and parses a JSON file. Throws InputError "FILE: cannot open (reason)", "FILE: larger than
// the limit of 256 MiB", "FILE: malformed JSON at line L, column C: ...", "FILE: field 'x':
// duplicate key", "FILE: field 'x': number ... is out of range (not finite)", "FILE: NUL byte at
// line L, column C" or "FILE: field 'x': nested deeper than 64 levels". Reads at most the limit from
// a stream that is not a regular file (a pipe, /dev/zero).
JsonDocument ReadJsonFile(const std::string& path);

// Large arrays read element by element: every element of an array at `path` (object keys, and "*"
// for any index of an enclosing array: {"views", "*", "points"}) is handed to `element` as soon as
// it is parsed, with its field path, and is not kept in the document, which holds an empty array
// in its place. `outer` holds the indices that matched the "*" (views[3].points[k] -> {3}). The
// file is read in blocks, not held: the peak memory of a file of point arrays is about what the
// caller keeps of its elements. `element` may throw InputError; the checks and messages of
// ReadJsonFile are the same.
class JsonField;
struct JsonArrayStream {
  std::vector<std::string> path;
  std::function<void(const JsonField& element, const std::vector<std::size_t>& outer)> element;
};
JsonDocument ReadJsonFile(const std::string& path, const JsonArrayStream& stream);

// The known key nearest to `key` (edit distance, case-insensitive), or "" when none is close.
std::string NearestKey(std::string_view key, const std::vector<std::string>& known);

// Parses JSON text with the same checks and messages; `file` names the source in messages.
nlohmann::json ParseJsonText(std::string_view text, const std::string& file);

// 1-based line and column of a byte offset in `text` (column counted in bytes).
void LineAndColumn(std::string_view text, std::size_t offset, int* line, int* column);

// "FILE: field 'PATH': CONDITION" (or "FILE: top level: CONDITION" for an empty path).
std::string FieldMessage(const std::string& file, const std::string& path,
                         const std::string& condition);

// A JSON value together with its file name and field path, for typed access with clear errors.
// Cheap to copy (holds a pointer to the value, which must outlive it).
class JsonField {
 public:
  JsonField(const nlohmann::json& value, std::string file, std::string path = "");

  const nlohmann::json& json() const { return *value_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  // The path as printed in messages: 'views[2].points[7]' or "top level".
  std::string Describe() const;

  // Throws InputError(FieldMessage(file, path, condition)).
  [[noreturn]] void Fail(const std::string& condition) const;

  bool IsObject() const { return value_->is_object(); }
  bool IsArray() const { return value_->is_array(); }
  bool IsNull() const { return value_->is_null(); }
  // Fails with "expected an object" / "expected an array" otherwise.
  const JsonField& RequireObject() const;
  const JsonField& RequireArray() const;

  // Object member access. operator[] requires the member ("missing 'name'", naming this field as
  // the parent); Find returns nullopt when it is absent (and fails if this is not an object).
  bool Has(std::string_view key) const;
  JsonField operator[](std::string_view key) const;
  std::optional<JsonField> Find(std::string_view key) const;
  // Member names, sorted (nlohmann::json does not keep the file's order).
  std::vector<std::string> Keys() const;
  // Strict schema: fails on the first member not in `known`, naming it, the object (`what`) and the
  // nearest known key: "unknown key 'K1' in camera (did you mean 'k1'?)". Requires an object.
  const JsonField& AllowOnly(std::initializer_list<std::string_view> known, std::string_view what) const;
  const JsonField& AllowOnly(const std::vector<std::string>& known, std::string_view what) const;

  // Array access. Size() requires an array; operator[](i) requires i < Size().
  std::size_t Size() const;
  JsonField operator[](std::size_t index) const;
  JsonField operator[](int index) const { return (*this)[static_cast<std::size_t>(index)]; }

  // Scalars. Number(): a finite JSON number ("expected a finite number"). Int(): an integer-valued
  // number within int range ("expected an integer"); 3.0 is accepted, 3.5 is not.
  double Number() const;
  int Int() const;
  bool Bool() const;
  std::string String() const;  // "expected a string"
  std::string NonEmptyString() const;

  // Fixed-size vectors of finite numbers: "expected N finite numbers".
  template <int N>
  Eigen::Matrix<double, N, 1> Vector() const {
    Eigen::Matrix<double, N, 1> v;
    ReadNumbers(N, v.data());
    return v;
  }
  // A vector of any length >= min_size of finite numbers.
  std::vector<double> Numbers(std::size_t min_size = 0) const;
  // A rows x cols matrix given row-major, either nested ([[..], [..]]) or flat (rows*cols numbers):
  // "expected a ROWSxCOLS matrix of finite numbers (row-major)".
  Eigen::MatrixXd Matrix(int rows, int cols) const;

 private:
  void ReadNumbers(int n, double* out) const;
  std::string ChildPath(std::string_view key) const;
  std::string ChildPath(std::size_t index) const;

  const nlohmann::json* value_;
  std::string file_;
  std::string path_;
};

// The one reader of rotation matrices and 4x4 rigid transforms (row-major, nested or flat) of every
// file: the rotation block must be orthonormal with determinant +1 to kRotationTolerance (robot
// controllers print few digits) and is then projected onto SO(3); a 4x4's last row must be 0 0 0 1
// to 1e-9. "the rotation block is not orthonormal with determinant +1 (to 1e-4)".
constexpr double kRotationTolerance = 1e-4;
Eigen::Matrix3d RotationFromJson(const JsonField& field);
Rigid3 RigidFromJson(const JsonField& field);

// Writing helpers: a JSON array of the numbers of a vector or of a matrix (row-major, nested rows).
// Non-finite values are written as null (JSON has no NaN/Inf); readers reject them.
nlohmann::json JsonNumber(double x);
nlohmann::json JsonArray(const Eigen::VectorXd& v);
nlohmann::json JsonMatrix(const Eigen::MatrixXd& m);

}  // namespace eyeinhand
