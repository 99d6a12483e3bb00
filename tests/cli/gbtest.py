"""Shared helpers for the CLI tests: where things are, how to run the binary, how to read glTF JSON
independently of gltf-bake (plain json + struct), so tests compare against the file itself."""
import json
import os
import struct
import subprocess
import unittest

BIN = os.environ.get("GLTF_BAKE", "gltf-bake")
TESTDATA = os.environ.get("GB_TESTDATA", "")
SHARED = os.environ.get("GB_SHARED_ASSETS", "")
SOURCE = os.environ.get("GB_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def run(*args, stdin=None, check=None):
    """Runs gltf-bake; returns (exit code, stdout text, stderr text)."""
    p = subprocess.run([BIN, *map(str, args)], input=stdin, capture_output=True, timeout=300)
    out = p.stdout.decode("utf-8", "replace")
    err = p.stderr.decode("utf-8", "replace")
    if check is not None and p.returncode != check:
        raise AssertionError(f"gltf-bake {' '.join(map(str, args))}: exit {p.returncode}, expected {check}\n{err}")
    return p.returncode, out, err


def read_gltf_json(path):
    """The JSON of a .gltf or .glb, parsed by Python's json module."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        length, ctype = struct.unpack_from("<II", data, 12)
        assert ctype == 0x4E4F534A
        return json.loads(data[20:20 + length].decode("utf-8"))
    return json.loads(data.decode("utf-8"))


def shared_assets():
    """Every .gltf/.glb under ../shared/assets (empty when it is absent)."""
    if not SHARED or not os.path.isdir(SHARED):
        return []
    found = []
    for root, _, files in os.walk(SHARED):
        for name in files:
            if name.endswith((".gltf", ".glb")):
                found.append(os.path.join(root, name))
    return sorted(found)


def manifest():
    path = os.path.join(TESTDATA, "manifest.json")
    if not TESTDATA or not os.path.exists(path):
        raise unittest.SkipTest("generated test data missing (run through ctest)")
    with open(path) as f:
        return json.load(f)
