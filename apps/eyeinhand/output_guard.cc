#include "output_guard.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>
#include <set>

#include "command.h"

namespace eyeinhand::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTempSuffix = ".eyeinhand-tmp";

std::map<const CLI::Option*, bool>& MarkedOutputs() {
  static std::map<const CLI::Option*, bool> marked;
  return marked;
}

// Temporaries a signal handler must remove (async-signal-safe: plain C strings, atomic count).
constexpr int kMaxSignalTemps = 512;
const char* g_signal_temps[kMaxSignalTemps];
std::atomic<int> g_num_signal_temps{0};

extern "C" void RemoveTempsAndReraise(int sig) {
  const int n = g_num_signal_temps.load();
  for (int i = 0; i < n && i < kMaxSignalTemps; ++i)
    if (g_signal_temps[i]) unlink(g_signal_temps[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void InstallSignalHandlers() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) std::signal(sig, RemoveTempsAndReraise);
  // Past a file-size limit (ulimit -f) a write fails with EFBIG and is reported, instead of a kill.
  std::signal(SIGXFSZ, SIG_IGN);
}

void RememberForSignals(const std::string& temp) {
  const int i = g_num_signal_temps.load();
  if (i >= kMaxSignalTemps) return;
  g_signal_temps[i] = strdup(temp.c_str());
  g_num_signal_temps.store(i + 1);
}

void ForgetForSignals() {
  const int n = g_num_signal_temps.exchange(0);
  for (int i = 0; i < n && i < kMaxSignalTemps; ++i) {
    free(const_cast<char*>(g_signal_temps[i]));
    g_signal_temps[i] = nullptr;
  }
}

fs::path FolderOf(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

// Same file for paths that may not exist yet: equal once the existing part is resolved.
bool SameTarget(const std::string& a, const std::string& b) {
  if (SameFile(a, b)) return true;
  std::error_code ec1, ec2;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ec1);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), ec2);
  return !ec1 && !ec2 && ca == cb;
}

std::string Errno() { return std::strerror(errno); }

CommandError WriteError(const std::string& path, const std::string& why) {
  return CommandError{kExitBadInput, path + ": cannot write output file (" + why + ")"};
}

void CollectInputs(const CLI::App& app, std::vector<std::string>* inputs,
                   std::vector<std::pair<const CLI::Option*, bool>>* outputs) {
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->count() == 0) continue;
    const auto marked = MarkedOutputs().find(opt);
    if (marked != MarkedOutputs().end()) {
      outputs->emplace_back(opt, marked->second);
      continue;
    }
    if (opt->get_expected_min() == 0) continue;  // a flag
    for (const std::string& v : opt->results()) {
      std::error_code ec;
      if (!v.empty() && fs::exists(v, ec) && !fs::is_directory(v, ec)) inputs->push_back(v);
    }
  }
  for (const CLI::App* s : app.get_subcommands()) CollectInputs(*s, inputs, outputs);
}

}  // namespace

CLI::Option* MarkOutput(CLI::Option* option, bool folder) {
  MarkedOutputs()[option] = folder;
  return option;
}

OutputGuard& Outputs() {
  static OutputGuard guard;
  return guard;
}

void OutputGuard::Begin(const CLI::App& sub) {
  InstallSignalHandlers();
  std::vector<std::pair<const CLI::Option*, bool>> outputs;
  CollectInputs(sub, &inputs_, &outputs);
  for (const auto& [opt, folder] : outputs) {
    for (const std::string& path : opt->results()) {
      const std::string what = opt->get_name();
      if (path.empty()) throw CommandError{kExitBadInput, what + ": empty path"};
      if (folder) {
        std::error_code ec;
        if (fs::exists(path, ec) && !fs::is_directory(path, ec))
          throw CommandError{kExitBadInput, what + " " + path + ": exists and is not a folder"};
        for (const std::string& in : inputs_)
          if (SameTarget(path, in)) throw CommandError{kExitBadInput, what + " " + path + ": is the input " + in};
        continue;
      }
      Declare(path, what);
    }
  }
}

void OutputGuard::AddInput(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec)) inputs_.push_back(path);
}

void OutputGuard::Check(const std::string& path, const std::string& what) const {
  if (path.empty()) throw CommandError{kExitBadInput, what + ": empty path"};
  const std::string name = what + " " + path;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw CommandError{kExitBadInput, name + ": is a folder"};
  const fs::path folder = FolderOf(path);
  if (!fs::is_directory(folder, ec))
    throw CommandError{kExitBadInput, name + ": folder '" + folder.string() + "' does not exist"};
  for (const std::string& in : inputs_)
    if (SameFile(path, in))
      throw CommandError{kExitBadInput,
                         name + ": is the input file " + in + " (refusing to overwrite it)"};
}

void OutputGuard::Declare(const std::string& path, const std::string& what) {
  Check(path, what);
  for (const auto& [other, other_what] : declared_)
    if (SameTarget(path, other))
      throw CommandError{kExitBadInput, what + " " + path + ": is also " + other_what + " " + other};
  declared_.emplace_back(path, what);
}

void OutputGuard::Stage(const std::string& path, std::string_view content) {
  Check(path, "output");
  for (const Staged& s : staged_)
    if (SameTarget(path, s.target))
      throw CommandError{kExitBadInput, path + ": written twice by one run (also as " + s.target + ")"};
  RemoveStaleTemporaries(path);
  const fs::path target(path);
  std::random_device rd;
  const std::string temp = (FolderOf(target) / ("." + target.filename().string() + "." +
                                                std::to_string(getpid()) + "." + std::to_string(rd()) +
                                                kTempSuffix))
                               .string();
  const int fd = open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw WriteError(path, Errno());
  RememberForSignals(temp);
  staged_.push_back({path, temp});
  struct stat st;
  if (stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) (void)fchmod(fd, st.st_mode & 07777);
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = n < 0 ? Errno() : "short write";
      close(fd);
      Abort();
      throw WriteError(path, why);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (fsync(fd) != 0 || close(fd) != 0) {
    const std::string why = Errno();
    Abort();
    throw WriteError(path, why);
  }
}

void OutputGuard::Commit() {
  std::set<std::string> folders;
  for (const Staged& s : staged_) {
    if (std::rename(s.temp.c_str(), s.target.c_str()) != 0) {
      const std::string why = Errno();
      Abort();
      throw WriteError(s.target, why);
    }
    folders.insert(FolderOf(s.target).string());
  }
  staged_.clear();
  ForgetForSignals();
  for (const std::string& f : folders) {
    const int fd = open(f.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
      (void)fsync(fd);
      close(fd);
    }
  }
}

void OutputGuard::Abort() noexcept {
  for (const Staged& s : staged_) unlink(s.temp.c_str());
  staged_.clear();
  ForgetForSignals();
}

int RemoveStaleTemporaries(const std::string& target) {
  const fs::path t(target);
  const std::string prefix = "." + t.filename().string() + ".";
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(FolderOf(t), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + std::strlen(kTempSuffix) || name.rfind(prefix, 0) != 0 ||
        !name.ends_with(kTempSuffix))
      continue;
    // ".NAME.PID.RANDOM.eyeinhand-tmp": remove it when process PID is gone.
    const std::string rest = name.substr(prefix.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos) continue;
    char* end_ptr = nullptr;
    const long pid = std::strtol(rest.substr(0, dot).c_str(), &end_ptr, 10);
    if (pid <= 0 || *end_ptr != '\0') continue;
    const std::string random = rest.substr(dot + 1, rest.size() - dot - 1 - std::strlen(kTempSuffix));
    if (random.empty() || random.find_first_not_of("0123456789") != std::string::npos) continue;
    if (pid == getpid()) continue;                                           // this run's own
    if (kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    std::error_code rec;
    if (fs::remove(it->path(), rec)) ++removed;
  }
  return removed;
}

StdoutCapture::StdoutCapture() {
  std::cout.flush();
  std::fflush(stdout);
  capture_fd_ = memfd_create("eyeinhand-stdout", MFD_CLOEXEC);
  if (capture_fd_ < 0) return;  // no capture: stdout goes straight through
  saved_fd_ = dup(STDOUT_FILENO);
  if (saved_fd_ < 0 || dup2(capture_fd_, STDOUT_FILENO) < 0) {
    if (saved_fd_ >= 0) close(saved_fd_);
    close(capture_fd_);
    saved_fd_ = capture_fd_ = -1;
  }
}

StdoutCapture::~StdoutCapture() {
  std::string ignored;
  Finish(false, &ignored);
}

bool StdoutCapture::Finish(bool emit, std::string* error) {
  std::cout.flush();
  const bool flushed = std::fflush(stdout) == 0 && std::cout.good();
  if (capture_fd_ < 0) {
    if (!flushed) *error = Errno();
    return flushed;
  }
  dup2(saved_fd_, STDOUT_FILENO);
  close(saved_fd_);
  saved_fd_ = -1;
  bool ok = true;
  if (emit) {
    if (!flushed) {
      ok = false;
      *error = "cannot flush";
    }
    std::signal(SIGPIPE, SIG_IGN);  // a closed pipe is a write error (EPIPE), not a silent death
    lseek(capture_fd_, 0, SEEK_SET);
    char buf[1 << 16];
    while (ok) {
      const ssize_t n = read(capture_fd_, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      for (ssize_t done = 0; done < n;) {
        const ssize_t w = write(STDOUT_FILENO, buf + done, static_cast<std::size_t>(n - done));
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
          *error = w < 0 ? Errno() : "short write";
          ok = false;
          break;
        }
        done += w;
      }
    }
  }
  close(capture_fd_);
  capture_fd_ = -1;
  return ok;
}

}  // namespace eyeinhand::cli
