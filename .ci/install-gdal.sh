#!/usr/bin/env bash
# Installs GDAL's command-line tools and Python bindings for the archive's
# independent checks (tests/it/archive.rs): `ogrinfo` counts the rows and
# `validate_gpkg.py` (osgeo_utils/samples) validates the GeoPackage.
# Debian's packages `gdal-bin` and `python3-gdal`; needs root.
set -euo pipefail

have() {
    command -v ogrinfo >/dev/null 2>&1 &&
        /usr/bin/python3 -c 'import osgeo_utils.samples.validate_gpkg' >/dev/null 2>&1
}

if have; then
    echo "install-gdal: $(ogrinfo --version) already installed"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi

export DEBIAN_FRONTEND=noninteractive
for attempt in 1 2 3; do
    if $SUDO apt-get update -qq && $SUDO apt-get install -y -qq gdal-bin python3-gdal; then
        break
    fi
    if [ "$attempt" -eq 3 ]; then
        echo "install-gdal: apt-get could not install gdal-bin python3-gdal" >&2
        exit 1
    fi
    sleep $((attempt * 5))
done

have
ogrinfo --version
