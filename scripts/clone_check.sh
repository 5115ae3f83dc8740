#!/usr/bin/env bash
# A clone is the whole product: from a copy of the repository's files in a new temporary folder (nothing beside
# it), run the README's run command and the dam-break validation. Called last by scripts/test.sh;
# the build's dependencies are reused from this checkout's target/ (only the sphflume crates build again, since
# their path differs).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/sphflume"
# The files a clone has: tracked ones, and new ones git does not ignore.
git ls-files -z --cached --others --exclude-standard \
  | (tar --null --files-from=- --ignore-failed-read -cf - 2>/dev/null || true) \
  | tar -xf - -C "$tmp/sphflume"
cd "$tmp/sphflume"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
echo "== from a copy in $tmp/sphflume: the README's run command"
cargo run --locked -- run examples/scenes/dam_break_zheng2012.toml --out out/dam_break --quiet
for f in series.csv summary.json plots/surge_front.svg plots/surge_front.png reference/front.csv; do
  if [ ! -s "out/dam_break/$f" ]; then
    echo "clone check: the run wrote no out/dam_break/$f" >&2
    exit 1
  fi
done
echo "== from the copy: the dam-break validation"
cargo test --locked --test validation -- dam_break --nocapture
