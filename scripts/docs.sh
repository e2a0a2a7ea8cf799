#!/usr/bin/env bash
# The documentation site: every sample output checked against the build
# (scripts/docs_samples.py), every ```sh block run or marked not run with
# its reason (scripts/docs_commands.py), then the MkDocs site built in
# strict mode (every page in the nav, no link to a missing page) into
# BUILD/site.
#   scripts/docs.sh            check and build (CI runs this)
#   scripts/docs.sh --update   rewrite the samples from the build first
# The build must exist (scripts/test.sh or cmake --build build).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${CONFGATE_BUILD_DIR:-build}
if [ ! -x "$BUILD_DIR/bin/confgate" ]; then
  echo "scripts/docs.sh: no $BUILD_DIR/bin/confgate: build first (scripts/test.sh or cmake --build $BUILD_DIR)" >&2
  exit 2
fi
if [ "${1:-}" = "--update" ]; then
  python3 scripts/docs_samples.py --bin "$BUILD_DIR/bin" --update
fi
python3 scripts/docs_samples.py --bin "$BUILD_DIR/bin" --check
python3 scripts/docs_commands.py --bin "$BUILD_DIR/bin" --check
mkdocs build --strict --quiet -d "$BUILD_DIR/site"
echo "docs: site in $BUILD_DIR/site"
