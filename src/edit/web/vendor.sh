#!/usr/bin/env bash
# Refreshes the three.js files that `tabby edit` ships inside the binary, from the package
# pinned in package.json and package-lock.json, and writes vendor/MANIFEST: the lock file's
# integrity of the package tarball, and the sha256 of each shipped file as the tarball holds
# it. `tests/suite/edit_page.rs` checks the shipped files against the manifest, and the
# manifest against the lock file, so `cargo build` needs no npm and a changed file is caught.
#
# Run it after changing the pinned version: `src/edit/web/vendor.sh` (needs npm).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$here/package.json" "$here/package-lock.json" "$work/"
(cd "$work" && npm ci --ignore-scripts --no-audit --no-fund --silent)
package="$work/node_modules/three"
files=(build/three.module.min.js build/three.core.min.js examples/jsm/controls/OrbitControls.js LICENSE)
mkdir -p "$here/vendor"
version="$(node -p "require('$package/package.json').version")"
integrity="$(node -p "require('$here/package-lock.json').packages['node_modules/three'].integrity")"
{
  echo "# three.js files shipped by tabby edit; written by vendor.sh, do not edit"
  echo "package three $version"
  echo "integrity $integrity"
  for f in "${files[@]}"; do
    cp "$package/$f" "$here/vendor/$(basename "$f")"
    echo "sha256 $(sha256sum "$package/$f" | cut -d' ' -f1) $(basename "$f") $f"
  done
} > "$here/vendor/MANIFEST"
echo "vendor.sh: three $version, ${#files[@]} files in $here/vendor"
