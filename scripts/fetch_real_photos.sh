#!/usr/bin/env bash
# Fetch the real photos of docs/real_photos.md that are not CCP's (a back view, two people, arms
# raised or held out, two clips; listed with their repository, commit and sha256 in
# src/garmentnet/eval/real_photos_extra.tsv) into DEST/<folder>/<path>, and check the sums.
#   bash scripts/fetch_real_photos.sh [DEST]     (default: datasets/real_photos; about 7 MB)
set -euo pipefail
DEST=${1:-datasets/real_photos}
LIST=src/garmentnet/eval/real_photos_extra.tsv
grep -v '^#' "$LIST" | tail -n +2 | while IFS=$'\t' read -r name folder repo commit path frames pose person box sha shows; do
  out="$DEST/$folder/$path"
  if [ ! -f "$out" ]; then
    tmp=$(mktemp -d)
    git clone --quiet --filter=blob:none --no-checkout "https://github.com/$repo" "$tmp/repo"
    mkdir -p "$(dirname "$out")"
    git -C "$tmp/repo" show "$commit:$path" > "$out.partial" && mv "$out.partial" "$out"
    rm -rf "$tmp"
  fi
  echo "$sha  $out" | sha256sum --check --quiet || { echo "error: $out: sha256 differs" >&2; exit 1; }
done
echo "$DEST: the real photos match their sha256"
