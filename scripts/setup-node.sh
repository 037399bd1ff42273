#!/bin/sh
# Install the test suite's node tools (package.json: the Khronos glTF validator,
# three.js, the reference for posing glTF files, and glTF-Transform's CLI, which makes
# the Draco and meshopt test files) into ./node_modules. Optional: without
# node and npm the tests that need them skip, saying why. Quiet and quick when they are
# installed already.
set -u
cd "$(dirname "$0")/.."
if [ -f node_modules/gltf-validator/package.json ] && [ -f node_modules/three/package.json ] \
    && [ -f node_modules/@gltf-transform/cli/package.json ] \
    && [ -f node_modules/meshoptimizer/package.json ] \
    && [ ! package-lock.json -nt node_modules/.package-lock.json ]; then
    exit 0
fi
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    echo "skinrender setup: node/npm not found; the glTF validator, three.js and glTF-Transform tests will skip (install nodejs and npm to run them)" >&2
    exit 0
fi
if ! npm ci --no-audit --no-fund --loglevel=error >/dev/null; then
    echo "skinrender setup: 'npm ci' failed; the glTF validator, three.js and glTF-Transform tests will skip" >&2
fi
exit 0
