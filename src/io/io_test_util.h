// Helpers shared by the io module's tests (not installed): the InputError message of a reader.
#pragma once

#include <string>

#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand::testing {

// The InputError message of f(), or "" when it does not throw.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The error of reading `text` as a camera named "cam.json" ("" when it reads).
inline std::string CameraError(const std::string& text) {
  return ErrorOf([&] { CameraFromJson(JsonField(ParseJsonText(text, "cam.json"), "cam.json")); });
}

}  // namespace eyeinhand::testing
