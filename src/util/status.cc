#include "eyeinhand/util/status.h"

#include "eyeinhand/util/error.h"

namespace eyeinhand {

std::string_view StatusName(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidInput: return "invalid_input";
    case Status::kDegenerate: return "degenerate";
    case Status::kNoConvergence: return "no_convergence";
    case Status::kUnreachable: return "unreachable";
  }
  return "unknown";
}

std::string OneLine(std::string message) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  while (!message.empty() && message.back() == ' ') message.pop_back();
  return message;
}

namespace internal {
void ThrowCheckFailure(const char* file, int line, const char* condition,
                       const std::string& message) {
  std::ostringstream out;
  out << file << ":" << line << ": check `" << condition << "` failed";
  if (!message.empty()) out << ": " << message;
  throw InvalidArgument(out.str());
}
}  // namespace internal

}  // namespace eyeinhand
