#!/usr/bin/env bash
# Regenerate requirements/last-known-good.txt: install the project into a fresh virtual
# environment with the newest versions its bounds allow, run the default test suite, and only if
# it passes, write the exact versions that passed. Reproduce a published result with
#   python -m pip install -e '.[dev]' -c requirements/last-known-good.txt
set -euo pipefail
cd "$(dirname "$0")/.."
venv="$(mktemp -d)/venv"
python -m venv "$venv"
# shellcheck disable=SC1091
source "$venv/bin/activate"
python -m pip install -e '.[dev]'
ruff check src tests examples benchmarks && python -m pytest
{
  echo "# The versions with which the default test suite last passed ($(date -u +%Y-%m-%d),"
  echo "# $(python --version), $(uname -m)); regenerate with scripts/update_lock.sh."
  python -m pip freeze --exclude-editable | grep -v '^photoporo'
} > requirements/last-known-good.txt.new
mv requirements/last-known-good.txt.new requirements/last-known-good.txt
echo "wrote requirements/last-known-good.txt"
