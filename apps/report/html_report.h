// The HTML report of `eyeinhand report` and `eyeinhand demo --out DIR` (docs/report.md): one
// self-contained page (inline SVG and CSS, no script, no external resource, a Content-Security-
// Policy that forbids loading anything) from the result files the tool writes. This module only
// formats: every number it shows is read from the result JSON (or, for the distortion field,
// computed from the camera stored there).
//
// Each plot is a <figure class="plot" data-plot="KIND" data-marks="N">; each table cell holding a
// number of the JSON carries it exactly in data-value (%.17g), so tests compare the page with the
// file.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "eyeinhand/io/json_util.h"

namespace eyeinhand::report {

enum class ResultKind { kCalibration, kHandEye, kValidation, kZeros, kSimulate, kDemo };

// "calibration", "handeye", "validation", "zeros", "simulate", "demo".
std::string_view ResultKindName(ResultKind kind);

// Which result of the tool `doc` holds (by its keys): RESULT.json of calibrate, X.json of handeye,
// the JSON of validate, zeros (zeros.json / `zeros --format json`), `simulate --format json`,
// demo.json. Throws InputError "FILE: top level: not a result of eyeinhand ..." otherwise.
ResultKind DetectResultKind(const JsonDocument& doc);

// The plot kinds (data-plot) a result of this kind shows when its data is present.
std::vector<std::string> ExpectedPlots(ResultKind kind);

// The <section> of one result: its summary, plots and tables. Throws InputError naming the file
// and the field for a missing or mistyped value.
std::string ResultSection(const JsonDocument& doc);

// A whole page titled `title` with one section per document, in order.
std::string ReportPage(const std::string& title, const std::vector<JsonDocument>& docs);

// The stage files `eyeinhand demo --out DIR` writes beside demo.json (zeros.json, RESULT.json,
// X.json, validation.json), read from the folder of `demo_path`. Missing ones are
// skipped; an unreadable one throws InputError.
std::vector<JsonDocument> ReadDemoStageFiles(const std::string& demo_path);

}  // namespace eyeinhand::report
