#!/usr/bin/env bash
# Installs headless Chromium for the viewer's browser test (tests/it/view.rs)
# when /usr/bin/chromium is missing. Debian's package `chromium`; needs root.
set -euo pipefail

if [ -x /usr/bin/chromium ]; then
    echo "install-browser: $(/usr/bin/chromium --version 2>/dev/null || echo chromium) already installed"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi

export DEBIAN_FRONTEND=noninteractive
for attempt in 1 2 3; do
    if $SUDO apt-get update -qq && $SUDO apt-get install -y -qq chromium; then
        break
    fi
    if [ "$attempt" -eq 3 ]; then
        echo "install-browser: apt-get could not install chromium" >&2
        exit 1
    fi
    sleep $((attempt * 5))
done

/usr/bin/chromium --version
