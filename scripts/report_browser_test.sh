#!/usr/bin/env bash
# The HTML report in headless Chromium (tests/browser/report_browser_test.cc, ctest label `browser`):
# no console message, every plot laid out and inked, a screenshot checked. Skipped when Chromium is
# not installed (scripts/install-deps.sh installs it).
#   scripts/report_browser_test.sh [SCREENSHOT.png]   also keep the demo page's screenshot there
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ -n "${1:-}" ]]; then
  export EYEINHAND_REPORT_SCREENSHOT="$(realpath -m "$1")"
fi
ctest --test-dir build -L browser --output-on-failure
