#!/usr/bin/env bash
# Quick start, command 1: set everything up, then run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
exec build/bin/graph2nav demo "$@"
