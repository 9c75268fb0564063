#!/usr/bin/env bash
# The one test command: the Rust workspace's tests, then the Python package's (photonlab-py).
#
# Runs `cargo test --workspace --profile release-tests --locked` (release's optimisation without
# its LTO, see Cargo.toml; the experiments and fixture writers excluded, the Python extension
# built in the same run) and every Rust example it built, runs the NUC tests again on the portable kernels from the binaries
# just built (PHOTONLAB_SIMD=portable is read at run time), then makes a venv in target/py-venv
# with the package's dependencies and test extras from PyPI and the package as that same cargo
# run built it, runs pytest on crates/photonlab-py/tests against the CLI binary built from the
# same tree, then every examples/python/*.py. Fails if pytest collects no test (exit 5).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
# One build profile for everything below: the tests, the examples, the CLI pytest compares with
# and the Python extension.
PROFILE=release-tests
OUT="$ROOT/target/$PROFILE"

PYTHON=${PYTHON:-python3}
VENV="$ROOT/target/py-venv"
# Crates checked by clippy only (research harnesses, fixture writers).
EXCLUDE="--exclude photonlab-experiments --exclude photonlab-tools"
# The Python extension (no Rust tests) is built in the same cargo run as the tests, so it
# shares their dependency builds: a separate maturin build resolves features without the
# dev-dependencies and would compile the whole tree a second time.
FEATURES="--features photonlab-py/extension-module"

echo "== cargo test --workspace --profile $PROFILE --locked"
cargo test --workspace $EXCLUDE $FEATURES --profile "$PROFILE" --locked

# The user examples (crates/*/examples/*.rs): `cargo test` above built each of them into
# target/$PROFILE/examples/; each must run on the bundled assets and exit 0. Only the examples
# with a source are run (the directory also holds stale and hashed copies).
echo "== Rust examples"
for src in crates/*/examples/*.rs; do
  name=$(basename "$src" .rs)
  exe="$OUT/examples/$name"
  if [ ! -x "$exe" ]; then
    echo "$exe is missing after cargo test" >&2
    exit 1
  fi
  echo "-- $src"
  if ! "$exe" >/dev/null; then
    echo "example $name failed" >&2
    exit 1
  fi
done

echo "== NUC tests on the portable kernels (the AVX2 and portable builds must agree)"
# The same build, listed without compiling anything again; its library and integration test
# binaries of photonlab-nuc run once more with the portable kernels forced.
# The same run's artifacts, listed as JSON (nothing is compiled again).
ARTIFACTS=$(cargo test --workspace $EXCLUDE $FEATURES --profile "$PROFILE" --locked --no-run \
  --message-format=json 2>/dev/null)
NUC_TESTS=$(printf '%s\n' "$ARTIFACTS" | "$PYTHON" -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    t = m.get("target") or {}
    if m.get("reason") == "compiler-artifact" and m.get("executable") \
            and "photonlab-nuc" in m.get("package_id", "") \
            and t.get("kind") in (["lib"], ["test"]):
        print(m["executable"])
')
if [ -z "$NUC_TESTS" ]; then
  echo "no photonlab-nuc test binary found" >&2
  exit 1
fi
for t in $NUC_TESTS; do
  (cd "$ROOT/crates/photonlab-nuc" && PHOTONLAB_SIMD=portable "$t" -q)
done

# The CLI the Python tests compare with: `cargo test` above built it for the CLI's integration
# tests (a separate `cargo build -p photonlab-cli` would resolve features differently and
# rebuild the whole tree).
if [ ! -x "$OUT/photonlab" ]; then
  echo "$OUT/photonlab is missing after cargo test" >&2
  exit 1
fi

echo "== the Python extension, with the tests' features"
# `cargo test` builds no library without tests of its own; `--lib --tests` resolves features
# as it did (dev-dependencies included), so only pyo3 and the binding are compiled here.
EXTENSION=$(cargo build --workspace $EXCLUDE $FEATURES --profile "$PROFILE" --locked --lib --tests \
  --message-format=json-render-diagnostics | "$PYTHON" -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and "cdylib" in (m.get("target") or {}).get("kind", []):
        print("\n".join(f for f in m["filenames"] if f.endswith(".so")))
')

echo "== Python venv ($VENV): the package's dependencies, then the package as built above"
if [ ! -x "$VENV/bin/python" ]; then
  "$PYTHON" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --upgrade pip
# The dependencies and test extras, read from pyproject.toml (one list of them).
if ! "$VENV/bin/python" -c "import tomllib" 2>/dev/null; then
  "$VENV/bin/python" -m pip install --quiet tomli
fi
DEPS=$("$VENV/bin/python" - "$ROOT/crates/photonlab-py/pyproject.toml" <<'PY'
import sys
try:
    import tomllib
except ImportError:
    import tomli as tomllib
with open(sys.argv[1], "rb") as f:
    project = tomllib.load(f)["project"]
print("\n".join(project["dependencies"] + project["optional-dependencies"]["test"]))
PY
)
mapfile -t DEP_LIST <<<"$DEPS"
"$VENV/bin/python" -m pip install --quiet "${DEP_LIST[@]}"
# The package as maturin lays it out (python-source = "python", module photonlab._native):
# its Python sources and the extension cargo just built, replacing any earlier copy.
SITE=$("$VENV/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
rm -rf "$SITE/photonlab"
cp -r "$ROOT/crates/photonlab-py/python/photonlab" "$SITE/photonlab"
if [ -z "$EXTENSION" ] || [ ! -f "$EXTENSION" ]; then
  echo "the Python extension (photonlab-py's cdylib) is missing after cargo test" >&2
  exit 1
fi
cp "$EXTENSION" "$SITE/photonlab/_native.abi3.so"

echo "== pytest crates/photonlab-py/tests"
cd "$ROOT/crates/photonlab-py"
set +e
PHOTONLAB_BIN="$OUT/photonlab" "$VENV/bin/python" -m pytest -q -p no:cacheprovider -o faulthandler_timeout=300 tests
status=$?
set -e
if [ "$status" -eq 5 ]; then
  echo "pytest collected no tests: failing (the Python tests must run)" >&2
  exit 1
fi
if [ "$status" -ne 0 ]; then
  exit "$status"
fi

# The Python examples, from the repository root (they read assets/ by relative path).
echo "== Python examples"
cd "$ROOT"
for ex in examples/python/*.py; do
  echo "-- $ex"
  if ! "$VENV/bin/python" "$ex" >/dev/null; then
    echo "$ex failed" >&2
    exit 1
  fi
done
