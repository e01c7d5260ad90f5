#!/usr/bin/env bash
# Checks the GeoJSON and KML that `sonar-landmarks detect` writes with GDAL's ogrinfo, a reader
# independent of ours. Not part of CI (it needs gdal-bin: `apt-get install gdal-bin`); the
# test suite checks the GeoJSON with the geojson crate instead.
# Usage: bash xtask/gis-check.sh [survey.xtf]   (default: the bundled Scotsman line)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v ogrinfo >/dev/null || { echo "gis-check: ogrinfo not found (apt-get install gdal-bin)" >&2; exit 1; }
input="${1:-fixtures/xtf/scotsman-iver2.xtf}"
out="target/gis-check"
mkdir -p "$out"
for format in geojson kml; do
  cargo run --quiet --release -p sonar-cli -- detect "$input" -o "$out/detections.$format"
  echo "== $format"
  ogrinfo -ro -al -so "$out/detections.$format"
done
cargo run --quiet --release -p sonar-cli -- waterfall "$input" --georef --detections -o "$out/mosaic.png"
echo "== mosaic (PNG and world file)"
gdalinfo "$out/mosaic.png" | grep -E "Driver|Size is|Origin|Pixel Size|Upper Left|Lower Right"
