#!/usr/bin/env bash
# Copies the real DualSPHysics files of shared/ into the (gitignored) seed corpus of jbd_read.
# Usage: fuzz/seed.sh [SHARED_DIR]   (default: ../shared beside the repository)
# Files above MAX_SEED_BYTES (default 300000) are left out: big Part files differ from the small
# ones only in array data, and large inputs slow libFuzzer down.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
shared="${1:-$here/../../shared}"
dest="$here/corpus/jbd_read"
max="${MAX_SEED_BYTES:-300000}"
mkdir -p "$dest"
n=0
while IFS= read -r -d '' f; do
    # Flattened path as the name, so equal base names (Part_0005.bi4) do not collide.
    rel="${f#"$shared"/}"
    cp "$f" "$dest/${rel//\//__}"
    n=$((n + 1))
done < <(find "$shared/spec/examples" "$shared/fixtures" -type f \
    \( -name '*.bi4' -o -name '*.ibi4' -o -name '*.obi4' \) -size -"$((max + 1))"c -print0)
echo "seeded $n files into $dest"
