#!/usr/bin/env bash
# Lists the C/C++ files that clang-format (.clang-format) would change; exit
# status 1 when there is one. Fix with: clang-format -i <files>
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null || { echo "clang-format not installed (apt install clang-format)"; exit 2; }
status=0
while IFS= read -r f; do
  if ! clang-format --dry-run -Werror "$f" > /dev/null 2>&1; then
    echo "needs formatting: $f"
    status=1
  fi
done < <(git ls-files '*.cpp' '*.hpp' '*.c' '*.h')
exit $status
