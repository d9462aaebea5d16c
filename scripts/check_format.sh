#!/usr/bin/env bash
# Fails, naming the files, when a C++ file differs from what clang-format makes of it with
# .clang-format. Fix with: git ls-files '*.cpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
unformatted=()
while IFS= read -r file; do
  if ! clang-format --dry-run --Werror "$file" > /dev/null 2>&1; then unformatted+=("$file"); fi
done < <(git ls-files '*.cpp' '*.h')
if [ ${#unformatted[@]} -gt 0 ]; then
  echo "not formatted by .clang-format (run: git ls-files '*.cpp' '*.h' | xargs clang-format -i):" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  exit 1
fi
echo "format: $(git ls-files '*.cpp' '*.h' | wc -l) files as .clang-format makes them"
