// Errors that are not expected outcomes.
//
//  * InvalidArgument: a caller bug (violated API precondition), thrown with file and line by
//    EYEINHAND_CHECK. Not for user data: user data gets a Status in a result struct.
//  * InputError: malformed user input found while reading a file (io module). Its message is one
//    line naming the file and the field or condition; the CLI prints it and exits with code 2.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace eyeinhand {

class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `message` with line breaks replaced by spaces and trailing spaces removed: errors are one line
// (the CLI prints them so, the Python module raises them so).
std::string OneLine(std::string message);

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* condition,
                                    const std::string& message);
}  // namespace internal

}  // namespace eyeinhand

// Throws eyeinhand::InvalidArgument("file:line: check `cond` failed: message") when cond is false.
#define EYEINHAND_CHECK(cond, message)                                                    \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::ostringstream eyeinhand_check_stream_;                                         \
      eyeinhand_check_stream_ << message;                                                 \
      ::eyeinhand::internal::ThrowCheckFailure(__FILE__, __LINE__, #cond,                 \
                                               eyeinhand_check_stream_.str());            \
    }                                                                                     \
  } while (false)
