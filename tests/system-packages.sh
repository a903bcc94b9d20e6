#!/usr/bin/env bash
# The system packages `make test` needs besides Rust, gcc and Python 3: valgrind (memcheck of
# the FMUs, tests/c/) and Debian's chromium (the HTML reports in a headless browser). Installs
# the missing ones with apt-get when run as root; otherwise stops at once with the one command
# to run. FLEXLINK_ASSUME_NOT_ROOT=1 takes the second branch even as root (for its own test).
set -euo pipefail
missing=()
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || missing+=(chromium)
((${#missing[@]} == 0)) && exit 0
if [[ ${EUID:-$(id -u)} -eq 0 && -z ${FLEXLINK_ASSUME_NOT_ROOT:-} ]]; then
    echo "make test: installing ${missing[*]} with apt-get" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "${missing[@]}" >/dev/null
else
    echo "make test: ${missing[*]} missing; run: sudo apt-get install -y ${missing[*]}" >&2
    exit 1
fi
