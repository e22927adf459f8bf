#!/usr/bin/env bash
# Fetch Clothing Co-Parsing (Yang, Luo & Lin, CVPR 2014; Apache-2.0) at the commit the project's
# evaluation list was made from, and check the 48 evaluation photos' sha256 sums.
#   bash scripts/fetch_ccp.sh [DEST]     (default: datasets/ccp; about 140 MB)
# Then: python -m garmentnet.eval.real_photos --ccp DEST ...   (docs/real_photos.md)
set -euo pipefail
DEST=${1:-datasets/ccp}
COMMIT=fe34fb77721a9973fbae92c05f7f12b664d10110
PY=${PY:-.venv/bin/python}
if [ ! -d "$DEST/photos" ]; then
  git clone --quiet https://github.com/bearpaw/clothing-co-parsing "$DEST.partial"
  git -C "$DEST.partial" checkout --quiet "$COMMIT"
  mv "$DEST.partial" "$DEST"
fi
"$PY" -m garmentnet.eval.real_photos --ccp "$DEST" --check
