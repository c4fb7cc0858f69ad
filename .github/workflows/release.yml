# Releases: on a pushed version tag (v0.1, ...), the addon package is built and checked by the same
# command the test suite runs (tools/cadenza package, which tools/run_tests.py runs through
# tools/package.py), and build/package/cadenza-VERSION.zip is attached to the tag's GitHub release,
# with the version's CHANGELOG.md entry as its notes. The tag must match plugin.cfg's version.
# The demo job then attaches the standalone demo's zips (cadenza-demo-PLATFORM-x86_64.zip).
name: Release

on:
  push:
    tags:
      - "v*"

permissions:
  contents: write # create the release and upload its asset

concurrency:
  group: release-${{ github.ref }}
  cancel-in-progress: false

jobs:
  package:
    runs-on: ubuntu-latest
    timeout-minutes: 120
    steps:
      - name: Check out the tag
        uses: actions/checkout@v4

      - name: Check the tag against plugin.cfg and CHANGELOG.md
        run: |
          set -euo pipefail
          version=$(sed -n 's/^version *= *"\(.*\)"[[:space:]]*$/\1/p' godot_project/addons/cadenza/plugin.cfg)
          if [ -z "$version" ] || [ "$GITHUB_REF_NAME" != "v$version" ]; then
            echo "::error::the tag $GITHUB_REF_NAME does not match plugin.cfg's version '$version' (expected v$version)"
            exit 1
          fi
          awk -v heading="## [$version]" '
            index($0, "## [") == 1 { if (found) exit; found = (index($0, heading) == 1); next }
            found && !/^\[[^]]*\]: /' CHANGELOG.md >"$RUNNER_TEMP/notes.md"
          if ! grep -q '[^[:space:]]' "$RUNNER_TEMP/notes.md"; then
            echo "::error::CHANGELOG.md has no entry for ## [$version]"
            exit 1
          fi
          echo "VERSION=$version" >>"$GITHUB_ENV"

      # tools/cadenza builds its Debian sid toolchain root with debootstrap, as root. The runner's
      # apt mirror is Ubuntu's, so the root comes from Debian's own mirror, checked with its keyring.
      - name: Install debootstrap and Debian's archive keyring
        run: sudo apt-get update -q && sudo apt-get install -y -q debootstrap debian-archive-keyring

      - name: Build and check the package
        run: sudo env CADENZA_MIRROR=http://deb.debian.org/debian tools/cadenza package

      - name: Attach the zip to the release
        env:
          GH_TOKEN: ${{ secrets.GITHUB_TOKEN }}
        run: |
          set -euo pipefail
          zip="build/package/cadenza-$VERSION.zip"
          test -f "$zip"
          if gh release view "$GITHUB_REF_NAME" >/dev/null 2>&1; then
            gh release upload "$GITHUB_REF_NAME" "$zip" --clobber
          else
            gh release create "$GITHUB_REF_NAME" "$zip" --verify-tag \
              --title "Cadenza $VERSION" --notes-file "$RUNNER_TEMP/notes.md"
          fi

  # The standalone demo for musicians: Godot's own templates built from source (about an hour of
  # CPU per platform, so not in the test suite), exported, run through their self-tests on the
  # runner's own system and under Wine (tools/cadenza check-demo), then attached to the release
  # the package job made.
  demo:
    needs: package
    runs-on: ubuntu-latest
    timeout-minutes: 240
    steps:
      - name: Check out the tag
        uses: actions/checkout@v4

      - name: Install debootstrap and Debian's archive keyring
        run: sudo apt-get update -q && sudo apt-get install -y -q debootstrap debian-archive-keyring

      - name: Build, export and check the demo for Linux and Windows
        run: sudo env CADENZA_MIRROR=http://deb.debian.org/debian CADENZA_NICE=0 tools/cadenza check-demo

      - name: Attach the demo zips to the release
        env:
          GH_TOKEN: ${{ secrets.GITHUB_TOKEN }}
        run: |
          set -euo pipefail
          gh release upload "$GITHUB_REF_NAME" build/export/cadenza-demo-linux-x86_64.zip \
            build/export/cadenza-demo-windows-x86_64.zip --clobber
