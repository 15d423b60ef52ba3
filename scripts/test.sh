#!/usr/bin/env bash
# The README's test command: installs what is missing, builds (Release) and runs every test,
# including the ones labelled `slow` (long Monte-Carlo runs). ctest -LE slow skips those.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 900
