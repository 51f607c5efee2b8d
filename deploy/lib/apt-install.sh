# SPDX-License-Identifier: BSD-3-Clause
# Sourced by deploy/install-deps.sh and deploy/install-train-deps.sh.
#
# gads_apt_install NAME PACKAGE...
#   Installs the Debian packages among PACKAGE... that are not installed yet,
#   with one `apt-get update` only when something is missing (idempotent;
#   uses sudo when not root). NAME prefixes the messages.
gads_apt_install() {
  local name="$1"
  shift
  local missing=() p
  for p in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    echo "$name: all $# packages already installed"
    return 0
  fi
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "$name: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  echo "$name: done"
}
