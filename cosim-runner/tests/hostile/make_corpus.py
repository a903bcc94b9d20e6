#!/usr/bin/env python3
"""Writes the hostile-archive corpus: about 40 `.fmu` files that a careful importer must refuse,
each with the words its one-line refusal must contain (cases.tsv: file, tab, expected text).

    python3 make_corpus.py OUT_DIR PLANT_FMU

PLANT_FMU (dist/FlexibleLink.fmu) provides a valid model description and library that most cases
start from and then break in one way. `cosim-runner/tests/hostile_corpus.rs` runs every case.
"""
import io
import os
import stat
import sys
import zipfile
import warnings
import zlib

# Duplicate names are the point of two cases.
warnings.simplefilter("ignore", UserWarning)

out_dir, plant = sys.argv[1], sys.argv[2]
os.makedirs(out_dir, exist_ok=True)
with zipfile.ZipFile(plant) as z:
    MD = z.read("modelDescription.xml")
    LIB_NAME = next(n for n in z.namelist() if n.startswith("binaries/linux64/"))
    LIB = z.read(LIB_NAME)
cases = []


def write(name, entries, expected, compression=zipfile.ZIP_DEFLATED):
    """entries: (name, bytes) or (ZipInfo, bytes)."""
    path = os.path.join(out_dir, name + ".fmu")
    with zipfile.ZipFile(path, "w", compression) as z:
        for entry, data in entries:
            z.writestr(entry, data)
    cases.append((name + ".fmu", expected))
    return path


def raw(name, data, expected):
    with open(os.path.join(out_dir, name + ".fmu"), "wb") as f:
        f.write(data)
    cases.append((name + ".fmu", expected))


def valid(md=MD, lib=LIB, extra=()):
    return [("modelDescription.xml", md), (LIB_NAME, lib), *extra]


def symlink(name, target):
    info = zipfile.ZipInfo(name)
    info.create_system = 3
    info.external_attr = (stat.S_IFLNK | 0o777) << 16
    return info, target


def md_with(old, new):
    assert old in MD, old
    return MD.replace(old, new, 1)


# Path escapes and odd names.
write("parent-traversal", valid(extra=[("../escaped.txt", b"x")]), "escaped.txt")
write("deep-parent-traversal", valid(extra=[("resources/../../../escaped.txt", b"x")]), "escaped.txt")
write("absolute-path", valid(extra=[("/tmp/absolute-escape.txt", b"x")]), "absolute-escape.txt")
write("backslash-traversal", valid(extra=[("..\\escaped.txt", b"x")]), "escaped.txt")
write("drive-prefix", valid(extra=[("C:/escaped.txt", b"x")]), "escaped.txt")
write("symlink-out", valid(extra=[symlink("resources/link", b"/etc/passwd")]), "resources/link")
write("symlink-dir", valid(extra=[symlink("binaries", b"/tmp")]), "binaries")
fifo = zipfile.ZipInfo("resources/fifo")
fifo.create_system = 3
fifo.external_attr = (stat.S_IFIFO | 0o644) << 16
write("special-file", valid(extra=[(fifo, b"")]), "resources/fifo")
write("dot-parent", valid(extra=[("./../escaped.txt", b"x")]), "escaped.txt")
write("duplicate-model-description", [("modelDescription.xml", MD), *valid()], "entries of the same name")
write("duplicate-library", [*valid(), (LIB_NAME, LIB)], "entries of the same name")

# Sizes.
bomb = zipfile.ZipInfo("resources/bomb.bin")
bomb.compress_type = zipfile.ZIP_DEFLATED
path = os.path.join(out_dir, "zip-bomb.fmu")
with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
    for name, data in valid():
        z.writestr(name, data)
    with z.open(bomb, "w", force_zip64=True) as f:
        zeros = bytes(1 << 24)
        for _ in range(72):  # 1.125 GiB of zeros, about 1 MB compressed
            f.write(zeros)
cases.append(("zip-bomb.fmu", "bomb.bin"))
many = [(f"resources/f{i}.txt", b"") for i in range(20000)]
write("too-many-entries", valid(extra=many), "entries")

# Not a zip, or a broken one.
raw("empty-file", b"", "zip")
raw("random-bytes", bytes((i * 7919 + 13) % 256 for i in range(4096)), "zip")
whole = open(write("truncated-source", valid(), "x"), "rb").read()
cases.pop()
os.remove(os.path.join(out_dir, "truncated-source.fmu"))
raw("truncated-half", whole[: len(whole) // 2], "zip")
raw("truncated-central-directory", whole[:-30], "zip")
raw("gzip-not-zip", zlib.compress(MD), "zip")

# What an FMU must hold.
write("no-model-description", [(LIB_NAME, LIB)], "modelDescription.xml")
write("no-linux64-binary", [("modelDescription.xml", MD), ("binaries/win64/FlexibleLink.dll", LIB)], "FlexibleLink.so")
write("library-not-elf", valid(lib=b"not a shared library"), "FlexibleLink.so")
write("library-empty", valid(lib=b""), "FlexibleLink.so")
write("library-missing-symbols", valid(lib=open("/lib/x86_64-linux-gnu/libm.so.6", "rb").read()), "fmi2")

# The model description.
write("wrong-guid", valid(md=md_with(b'guid="{', b'guid="{00000000-')), "fmi2Instantiate")
write("fmi-version-1", valid(md=md_with(b'fmiVersion="2.0"', b'fmiVersion="1.0"')), "fmiVersion")
write("fmi-version-3", valid(md=md_with(b'fmiVersion="2.0"', b'fmiVersion="3.0"')), "fmiVersion")
write("no-co-simulation", valid(md=MD.replace(b"<CoSimulation", b"<ModelExchange", 1)), "CoSimulation")
# The Co-Simulation element's identifier names the library the runner loads (the archive also
# declares Model Exchange, whose identifier comes first and is not what a CS master reads).
write("wrong-model-identifier", valid(md=md_with(b'<CoSimulation modelIdentifier="FlexibleLink"',
                                                 b'<CoSimulation modelIdentifier="Other"')), "Other.so")
write("truncated-xml", valid(md=MD[: len(MD) // 2]), "modelDescription.xml")
write("not-xml", valid(md=b"this is not XML at all"), "modelDescription.xml")
write("empty-xml", valid(md=b""), "modelDescription.xml")
write("non-utf8", valid(md=md_with(b'modelName="', b'modelName="\xff\xfe')), "modelDescription.xml")
write("utf16-bom", valid(md=b"\xff\xfe" + MD.decode().encode("utf-16-le")), "modelDescription.xml")
laughs = (b'<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
          + b"".join(b'<!ENTITY lol%d "%s">' % (i, (b"&lol%d;" % (i - 1) if i > 1 else b"&lol;") * 10)
                     for i in range(1, 10))
          + b"]>")
write("billion-laughs", valid(md=laughs + MD[MD.index(b"<fmiModelDescription"):].replace(
    b'description="', b'description="&lol9;', 1)), "modelDescription.xml")
xxe = b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>'
write("xxe", valid(md=xxe + MD[MD.index(b"<fmiModelDescription"):].replace(
    b'description="', b'description="&xxe;', 1)), "modelDescription.xml")
nest = 5000
deep = MD.replace(b"</fmiModelDescription>", b"<a>" * nest + b"</a>" * nest + b"</fmiModelDescription>")
write("deep-nesting", valid(md=deep), "deep")
write("no-guid", valid(md=md_with(b' guid="', b' guix="')), "guid")
write("bad-number", valid(md=MD.replace(b'start="', b'start="one', 1)), "start")
write("unknown-causality", valid(md=MD.replace(b'causality="output"', b'causality="sideways"', 1)), "causality")
write("unclosed-element", valid(md=MD.replace(b"</ModelVariables>", b"", 1)), "modelDescription.xml")

with open(os.path.join(out_dir, "cases.tsv"), "w") as f:
    for name, expected in cases:
        f.write(f"{name}\t{expected}\n")
print(len(cases), "cases in", out_dir)
