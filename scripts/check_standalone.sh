#!/usr/bin/env bash
# The repository must stand on its own: a clone with no ../shared beside it builds and passes
# its tests. Two checks, both failing (exit 1) on any reference to the shared folder:
#
#   1. grep (cheap, < 1 s): no tracked or untracked-but-not-ignored file, other than Markdown,
#      uses "../shared", "/shared/" or a "shared" path component outside a comment line (an
#      include_str!/include_bytes! path, a Cargo path, a file a test or script opens). Comment
#      lines (//, //!, ///, #, /* *) may still cite the report as
#      shared/reference/000_cc31a12ac4635ad0.txt. Reference data lives in tests/data/reference/,
#      the peer decks in benches/peers/decks/.
#   2. clone (expensive): `git clone` of the current HEAD into a fresh temporary folder whose
#      parents have no `shared` folder, then `cargo check --release --workspace --all-targets`
#      there (include_str!, include_bytes!, build scripts and Cargo paths are all resolved by
#      check; nothing is linked) and the peer harness's --help and decks. The check reuses
#      the main target folder (CARGO_TARGET_DIR, default <repo>/target), so dependencies and
#      build-script outputs (the bundled HDF5) are built once and kept; the workspace's own
#      crates are re-checked every time (the clone's files are new). Check-mode artifacts are
#      separate from `cargo build`/`cargo test` ones, so the clone never overwrites the test
#      binaries of the working tree. `--build` runs `cargo build --release --workspace
#      --all-targets` instead, in <repo>/target/standalone (a full build the first time; it is
#      kept out of the main target folder because a build there replaces the working tree's
#      artifacts with the clone's, and cargo then takes them as fresh for the working tree: its
#      uncommitted changes would go untested).
#
# Usage: scripts/check_standalone.sh [--grep-only] [--build]
# Only committed work is cloned (HEAD); the grep also sees uncommitted and untracked files.
# Needs what cargo needs for the workspace (CMAKE >= 3.26 for the bundled HDF5: scripts/test.sh
# sets it; if CMAKE is unset and Python's cmake package is installed, it is used).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$(pwd)"
SELF="scripts/check_standalone.sh"

grep_only=0
build=0
for a in "$@"; do
    case "$a" in
    --grep-only) grep_only=1 ;;
    --build) build=1 ;;
    -h | --help)
        sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
        exit 0
        ;;
    *)
        echo "check_standalone.sh: unknown option $a (use --grep-only, --build)" >&2
        exit 2
        ;;
    esac
done

# 1. grep. A hit is a line with the pattern that is not a comment line; Markdown is docs.
PATTERN='(\.\./shared|/shared/|["'\'']shared["'\''])'
COMMENT='^[^:]*:[0-9]+:[[:space:]]*(//|#|/\*|\*)'
list_files() {
    if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
        git ls-files -z --cached --others --exclude-standard -- ':(exclude)*.md' ":(exclude)$SELF"
    else # not a git checkout (a source archive): every file but build outputs
        find . \( -path ./target -o -path './target-*' -o -path ./.git -o -name __pycache__ \) -prune \
            -o -type f ! -name '*.md' ! -path "./$SELF" -print0 | sed -z 's#^\./##'
    fi
}
hits="$(list_files | xargs -0 -r grep -nIsE -- "$PATTERN" | grep -vE "$COMMENT" || true)"
if [ -n "$hits" ]; then
    echo "check_standalone: these lines use the shared folder beside the repository (../shared);" >&2
    echo "a clone without it would fail. Copy what they need into the repository" >&2
    echo "(tests/data/reference/, benches/peers/decks/) and point them there:" >&2
    echo "$hits" >&2
    exit 1
fi
echo "check_standalone: grep: no build- or run-time use of ../shared"
[ "$grep_only" = 1 ] && exit 0

# 2. clone of HEAD with no shared folder beside it (or above it).
tmp="$(mktemp -d "${TMPDIR:-/tmp}/pavegrid-standalone.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
d="$tmp"
while :; do
    if [ -e "$d/shared" ]; then
        echo "check_standalone: $d/shared exists, so the clone would see it; set TMPDIR elsewhere" >&2
        exit 1
    fi
    [ "$d" = / ] && break
    d="$(dirname "$d")"
done
head="$(git rev-parse HEAD)"
git clone -q --no-hardlinks "$ROOT" "$tmp/repo"
git -C "$tmp/repo" checkout -q --detach "$head"
echo "check_standalone: cloned $(git rev-parse --short HEAD) into $tmp/repo (no ../shared)"

if [ -z "${CMAKE:-}" ]; then
    if c="$(python3 -c 'import cmake, os; print(os.path.join(cmake.CMAKE_BIN_DIR, "cmake"))' 2>/dev/null)"; then
        export CMAKE="$c"
        export PATH="$(dirname "$c"):$PATH"
    fi
fi

start=$SECONDS
cd "$tmp/repo"
if [ "$build" = 1 ]; then
    export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target/standalone}"
    cargo build --release --workspace --all-targets
else
    export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
    cargo check --release --workspace --all-targets
fi
python3 benches/peers/compare.py --help >/dev/null
for f in gen_packing.py in.prep.liggghts in.liggghts bench_yade.py; do
    [ -f "benches/peers/decks/$f" ] || {
        echo "check_standalone: benches/peers/decks/$f missing in the clone" >&2
        exit 1
    }
done
echo "check_standalone: clone: builds without ../shared ($((SECONDS - start)) s, target $CARGO_TARGET_DIR)"
