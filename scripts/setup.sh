#!/usr/bin/env bash
# One command from a fresh Debian 12 machine: install, configure, build, run the main job.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/deps.sh"
"$here/scripts/build.sh"
"$here/scripts/main-job.sh"
