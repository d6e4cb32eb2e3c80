#!/usr/bin/env bash
# The main job. Until the simulator and firmware are closed in a loop, it runs the
# protocol round trip: encode one cycle's commands, decode them, print the bus budget.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/build/bin/rs485-roundtrip"
