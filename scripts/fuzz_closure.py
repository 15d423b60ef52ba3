#!/usr/bin/env python3
"""The repository files that decide what one fuzz harness can run, from a built tree.

Paths are relative to the source tree the build was configured from.

    scripts/fuzz_closure.py BUILD_DIR HARNESS                one path per line, relative to the repository
    scripts/fuzz_closure.py --fingerprint BUILD_DIR HARNESS  a digest of the code the harness can reach

Starting from the harness's own object file, finds the library objects a static link pulls in
(undefined symbols to their definers), then follows relocations symbol by symbol through those
objects (clang's coverage instrumentation gives every function its own section) from the harness's
functions and the static initialisers: an object counts when code or data defined in it is
reachable. The closure lists the sources of those objects and every repository header they include
(the compiler's depfiles, *.o.d), plus the build files. The fingerprint digests what those reached
symbols are: every reached function's and datum's bytes, each relocation by what it points at (a
global name, a local symbol's bytes, a literal's bytes), never by an address or a symbol number, and
the sanitizers' source locations without their line numbers; plus the harness's link line. Equal
fingerprints: the harness runs the same instructions on the same data. scripts/fuzz_campaign.sh
counts the CPU time of a chunk run at an earlier commit when its recorded fingerprint equals the
current build's (or, for a commit without one, when none of the closure's files changed since).
Needs `nm` and `readelf` (binutils); scripts/fuzz_closure_test.py tests both.
"""
import collections
import hashlib
import os
import re
import subprocess
import sys

# Which object file holds each harness's LLVMFuzzerTestOneInput (see fuzz/CMakeLists.txt: one
# compilation per harness).
HARNESS_SOURCES = {"fuzz_json_": "json_reader_fuzzer.cc", "fuzz_text_": "text_reader_fuzzer.cc",
                   "fuzz_image": "image_reader_fuzzer.cc"}


def harness_object(harness):
    source = next((s for p, s in HARNESS_SOURCES.items() if harness.startswith(p)), None)
    return None if source is None else f"fuzz/CMakeFiles/{harness}.dir/{source}.o"


# Files that change every harness without being compiled into it: the build's flags and sanitizers.
# (scripts/fuzz.sh, the runner, changes how inputs are explored, not the code that runs them.)
ALWAYS = ["CMakeLists.txt", "fuzz/CMakeLists.txt", "scripts/sanitize.sh"]
DEFINED = set("TDBRGSVWiu")


def fail(message):
    print(f"fuzz_closure.py: {message}", file=sys.stderr)
    sys.exit(2)


def library_objects(build):
    """The object files of the library's modules (not tests, apps, benchmarks or harnesses)."""
    objects = []
    src = os.path.join(build, "src")
    for root, _, files in os.walk(src):
        if root.endswith("_test.dir") or "/CMakeFiles/" not in root + "/":
            continue
        objects += [os.path.join(root, f) for f in files if f.endswith(".o")]
    return sorted(objects)


def symbols(objects):
    """defined[symbol] -> objects defining it (strong first); undefined[object] -> symbols."""
    out = subprocess.run(["nm", "-P", "-A", *objects], capture_output=True, text=True)
    if out.returncode != 0:
        fail(f"nm failed: {out.stderr.strip().splitlines()[:1]}")
    strong, weak = collections.defaultdict(list), collections.defaultdict(list)
    undefined = collections.defaultdict(set)
    for line in out.stdout.splitlines():
        head, _, rest = line.partition(": ")
        fields = rest.split()
        if len(fields) < 2:
            continue
        name, kind = fields[0], fields[1]
        if kind in "Uwv":
            undefined[head].add(name)
        elif kind in DEFINED:
            (weak if kind in "VWiu" else strong)[name].append(head)
    return strong, weak, undefined


def sources_of(obj, root):
    """The repository files the object was compiled from (its depfile), relative to root."""
    files = []
    dep = obj + ".d"
    if not os.path.exists(dep):
        fail(f"no depfile {dep}: build with a generator that writes them (CMake >= 3.20)")
    with open(dep) as f:
        text = f.read().replace("\\\n", " ")
    _, _, deps = text.partition(":")
    # Relative paths are relative to the directory the compiler ran in: the target's binary directory.
    cwd = obj.split("/CMakeFiles/")[0]
    for path in deps.split():
        path = os.path.realpath(path if os.path.isabs(path) else os.path.join(cwd, path))
        if path.startswith(root + os.sep):
            files.append(os.path.relpath(path, root))
    return files


# Relocations that say nothing about which code runs: debug information, unwind tables, and the
# sanitizers' own bookkeeping (coverage counters, globals registration).
SKIPPED_SECTIONS = (".rela.debug", ".rela.eh_frame", ".rela.gcc_except_table", ".rela__sancov",
                    ".rela.init_array", ".rela.fini_array", ".rela.data.rel.ro..L__unnamed")
RUNTIME_PREFIXES = ("__sancov", "__asan", "__ubsan", "__sanitizer", "__odr_asan", "___asan")
FINGERPRINT_VERSION = 2
PC_RELATIVE = ("R_X86_64_PC32", "R_X86_64_PLT32", "R_X86_64_GOTPCREL", "R_X86_64_GOTPCRELX",
               "R_X86_64_REX_GOTPCRELX", "R_X86_64_PC64")


class Elf:
    """One object file's sized symbols per section and its relocations (from readelf)."""

    def __init__(self, path):
        out = subprocess.run(["readelf", "-sW", path], capture_output=True, text=True)
        rel = subprocess.run(["readelf", "-rW", path], capture_output=True, text=True)
        if out.returncode != 0 or rel.returncode != 0:
            fail(f"readelf failed on {path}")
        self.symbols = {}  # index -> (name, type, bind, section index or 'UND', value, size)
        self.in_section = collections.defaultdict(list)  # section index -> [(value, size, index)]
        for line in out.stdout.splitlines():
            f = line.split()
            if len(f) < 7 or not f[0].endswith(":") or not f[0][:-1].isdigit():
                continue
            index = int(f[0][:-1])
            name = f[7] if len(f) > 7 else ""
            value, size, ndx = int(f[1], 16), int(f[2], 0), f[6]
            self.symbols[index] = (name, f[3], f[4], ndx, value, size)
            if ndx.isdigit() and size > 0 and f[3] in ("FUNC", "OBJECT"):
                self.in_section[int(ndx)].append((value, size, index))
        for entries in self.in_section.values():
            entries.sort()
        self.relocs = collections.defaultdict(list)  # section name -> [(offset, type, symbol, addend)]
        section, skip = None, True
        for line in rel.stdout.splitlines():
            if line.startswith("Relocation section '"):
                section = line.split("'")[1]
                skip = section.startswith(SKIPPED_SECTIONS)
                continue
            if skip:
                continue
            f = line.split()
            if len(f) < 3 or len(f[0]) != 16:
                continue
            try:
                offset, info = int(f[0], 16), int(f[1], 16)
            except ValueError:
                continue
            addend = 0
            if len(f) >= 2 and f[-2] in "+-" and len(f) >= 6:
                addend = int(f[-1], 16) * (1 if f[-2] == "+" else -1)
            self.relocs[section[len(".rela"):]].append((offset, f[2], info >> 32, addend))
        names = subprocess.run(["readelf", "-SW", path], capture_output=True, text=True).stdout
        self.section_name, self.section_data = {}, {}
        for line in names.splitlines():
            if line.strip().startswith("[") and "]" in line:
                number, _, rest = line.strip()[1:].partition("]")
                f = rest.split()
                if number.strip().isdigit() and len(f) >= 5:
                    self.section_name[int(number)] = f[0]
                    self.section_data[int(number)] = (f[1], int(f[3], 16), int(f[4], 16))
        self.path, self._bytes = path, None

    def read(self, section, start, length):
        """`length` bytes of `section` from `start` (zeros for NOBITS), clipped to the section."""
        kind, offset, size = self.section_data.get(section, ("NOBITS", 0, 0))
        start, end = max(0, start), min(size, start + max(0, length))
        if end <= start:
            return b""
        if kind == "NOBITS":
            return bytes(end - start)
        if self._bytes is None:
            with open(self.path, "rb") as f:
                self._bytes = f.read()
        return self._bytes[offset + start:offset + end]

    def node_at(self, section, offset):
        """The sized symbol of `section` covering `offset` (None: unsized data such as literals)."""
        for value, size, index in self.in_section.get(section, ()):
            if value <= offset < value + size:
                return index
        return None


def reached_objects(start, linked):
    """The objects holding code or data reachable from the harness object's functions.

    Follows relocations symbol by symbol (function sections: clang's coverage instrumentation puts
    each function in its own section), from every function of the harness's object and the static
    initialisers of every linked object. An object counts when one of its own (not weak: inline or
    template code comes from a header that the referring object's depfile lists) symbols is reached.
    """
    elves = {o: Elf(o) for o in linked}
    strong, weak = {}, collections.defaultdict(list)
    for o, elf in elves.items():
        for index, (name, kind, bind, ndx, _, _) in elf.symbols.items():
            if ndx.isdigit() and bind == "GLOBAL":
                strong[name] = (o, index)
            elif ndx.isdigit() and bind == "WEAK":
                weak[name].append((o, index))
    roots = [(start, i) for i, s in elves[start].symbols.items() if s[1] == "FUNC" and s[3].isdigit()]
    for o, elf in elves.items():
        roots += [(o, i) for i, s in elf.symbols.items() if s[0].startswith("_GLOBAL__sub_I_")]
    seen, todo, objects = set(roots), list(roots), {start}
    while todo:
        o, index = todo.pop()
        elf = elves[o]
        if isinstance(index, tuple):  # a section's unsized data: all of its relocations
            section, value, size = elf.section_name.get(index[1], ""), 0, 0
        else:
            name, kind, bind, ndx, value, size = elf.symbols[index]
            if bind != "WEAK":
                objects.add(o)
            section = elf.section_name.get(int(ndx), "") if ndx.isdigit() else ""
        for offset, rtype, target, addend in elf.relocs.get(section, ()):
            if size > 0 and not value <= offset < value + size:
                continue
            tname, tkind, tbind, tndx, _, _ = elf.symbols.get(target, ("", "", "", "UND", 0, 0))
            if tname.startswith(RUNTIME_PREFIXES):
                continue
            nodes = []
            if tkind == "SECTION" and tndx.isdigit():
                at = addend + 4 if rtype in PC_RELATIVE else addend
                hit = elf.node_at(int(tndx), at)
                if hit is None and at != addend:
                    hit = elf.node_at(int(tndx), addend)
                # Unsized data (literals, jump tables): its relocations as one node of the section.
                nodes.append((o, hit) if hit is not None else (o, ("section", int(tndx))))
            elif tndx.isdigit() and tbind == "LOCAL":
                nodes.append((o, target))
            elif tname in strong:
                nodes.append(strong[tname])
            elif tname in weak:
                nodes.append(next((n for n in weak[tname] if n[0] == o), weak[tname][0]))
            for node in nodes:
                if node not in seen:
                    seen.add(node)
                    todo.append(node)
    return objects, seen, elves


def target_of(elf, rtype, target, addend):
    """What a relocation points at: (section, offset) for section symbols and unsized local labels,
    the symbol index for sized local symbols, the name for global ones."""
    tname, tkind, tbind, tndx, tvalue, tsize = elf.symbols.get(target, ("", "", "", "UND", 0, 0))
    if tndx.isdigit() and (tkind == "SECTION" or (tbind == "LOCAL" and tsize == 0)):
        at = (addend + 4 if rtype in PC_RELATIVE else addend) + (tvalue if tkind != "SECTION" else 0)
        return ("at", int(tndx), at)
    if tndx.isdigit() and tbind == "LOCAL":
        return ("local", target)
    return ("name", tname, addend)


def masked_location(elf, section, at, data):
    """Sanitizer data in a writable section that starts with a source location {file, line, column}
    (a relocation at its first byte): the line and column zeroed, since a line that moved is not a
    change of code."""
    sname = elf.section_name.get(section, "")
    starts_with_pointer = any(r[0] == at for r in elf.relocs.get(sname, ()))
    if sname.startswith(".data") and starts_with_pointer and len(data) >= 16:
        return data[:8] + bytes(8) + data[16:]
    return data


# The build and source directories, as the compiler may have written them into strings (__FILE__,
# the sanitizers' source locations): replaced by a fixed name, so that the same commit built in
# another checkout or on another machine has the same fingerprint.
CHECKOUT_PATHS = []


def checkout_independent(text):
    for path, name in CHECKOUT_PATHS:
        text = text.replace(path.encode() + b"/", name)
    return text


def literal(elf, section, at):
    """What an unsized datum is (a string, a constant, the compiler's data for a sanitizer check):
    its section's kind, the 16 bytes at it (the widest constant), a string up to its NUL (read-only
    data), and what the relocations among those 16 bytes point at (by name, or by the string)."""
    sname = elf.section_name.get(section, "")
    window = masked_location(elf, section, at, elf.read(section, at, 16))
    text = b"" if sname.startswith(".data") else elf.read(section, at, 4096).split(b"\0", 1)[0]
    text = checkout_independent(text)
    pointers = []
    for offset, rtype, target, addend in elf.relocs.get(sname, ()):
        if at <= offset < at + 16:
            t = target_of(elf, rtype, target, addend)
            if t[0] == "at":
                pointed = checkout_independent(elf.read(t[1], t[2], 4096).split(b"\0", 1)[0]).hex()
            elif t[0] == "local":
                pointed = re.sub(r"\d+$", "", elf.symbols[t[1]][0])
            else:
                pointed = f"{t[1]}{t[2]:+d}"
            pointers.append(f"{offset - at}:{pointed}")
    return f"{sname}:{window.hex()}:{text.hex()}:{','.join(pointers)}"


def fingerprint(seen, elves):
    """A digest of the code and data reachable from the harness: the bytes of every reached function
    and object, with each relocation by what it points at (a global name; a local symbol's own bytes;
    a literal's bytes), never by an address or a symbol number that an edit elsewhere in the file
    would shift. Equal digests: the harness runs the same instructions on the same data."""
    shallow = {}

    def digest_of(o, index, deep):
        key = (o, index, deep)
        if key in shallow:
            return shallow[key]
        elf = elves[o]
        name, kind, bind, ndx, value, size = elf.symbols[index]
        section = int(ndx)
        h = hashlib.sha256()
        h.update(re.sub(r"\d+$", "", name).encode() if bind == "LOCAL" else name.encode())
        data = elf.read(section, value, size)
        relocs = [r for r in elf.relocs.get(elf.section_name.get(section, ""), ()) if value <= r[0] < value + size]
        if kind == "OBJECT" and name.startswith("__unnamed"):
            data = masked_location(elf, section, value, data)
        h.update(data)
        for offset, rtype, target, addend in relocs:
            t = target_of(elf, rtype, target, addend)
            if t[0] == "name":
                what = f"{t[1]}{t[2]:+d}"
            elif t[0] == "local":
                what = digest_of(o, t[1], False) if deep else re.sub(r"\d+$", "", elf.symbols[t[1]][0])
            else:
                hit = elf.node_at(t[1], t[2])
                if hit is not None:
                    hv = elf.symbols[hit][4]
                    what = (digest_of(o, hit, False) if deep else "sym") + f"@{t[2] - hv}"
                else:
                    what = literal(elf, t[1], t[2])
            h.update(f"|{offset - value} {rtype} {what}".encode())
        shallow[key] = h.hexdigest()
        return shallow[key]

    # A set: identical data reached twice (the sanitizers' per-function type records) counts once.
    digests = sorted({digest_of(o, index, True) for o, index in seen if not isinstance(index, tuple)})
    return hashlib.sha256("\n".join(digests).encode()).hexdigest()


def source_dir(build):
    """The source tree the build was configured from (CMakeCache.txt)."""
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return os.path.realpath(line.split("=", 1)[1].strip())
    except OSError:
        pass
    fail(f"{build} is not a configured build tree (no CMAKE_HOME_DIRECTORY in CMakeCache.txt)")


def main():
    args = sys.argv[1:]
    want_fingerprint = bool(args) and args[0] == "--fingerprint"
    if want_fingerprint:
        args = args[1:]
    if len(args) != 2:
        fail("usage: fuzz_closure.py [--fingerprint] BUILD_DIR HARNESS")
    build, harness = os.path.realpath(args[0]), args[1]
    root = source_dir(build)
    CHECKOUT_PATHS.extend([(build, b"BUILD/"), (root, b"SOURCE/")])
    start = harness_object(harness)
    if start is None:
        fail(f"unknown harness '{harness}'")
    start = os.path.join(build, start)
    if not os.path.exists(start):
        fail(f"no object {start}: build the harnesses first (scripts/sanitize.sh --readers)")
    objects = library_objects(build) + [start]
    strong, weak, undefined = symbols(objects)
    defines = collections.defaultdict(set)
    for table in (strong, weak):
        for name, definers in table.items():
            for definer in definers:
                defines[definer].add(name)
    # The objects a static link pulls in: a symbol already defined by a pulled-in object pulls
    # nothing more; a strong definition wins; an inline function or template instantiation (weak in
    # every object that uses it) pulls one definer, not all of them.
    linked, todo, resolved = {start}, [start], set(defines[start])
    while todo:
        obj = todo.pop(0)
        for name in sorted(undefined.get(obj, ())):
            if name in resolved:
                continue
            for definer in strong.get(name) or weak.get(name, [])[:1]:
                if definer not in linked:
                    linked.add(definer)
                    todo.append(definer)
                    resolved |= defines[definer]
    seen, nodes, elves = reached_objects(start, sorted(linked))
    if want_fingerprint:
        # The harness's link line (flags, runtime) is part of what runs; paths are the build's own.
        link = os.path.join(build, "fuzz", "CMakeFiles", f"{harness}.dir", "link.txt")
        with open(link) as f:
            flags = f.read().replace(build, "BUILD").replace(root, "SOURCE")
        # The leading number is this digest's version: a changed rule must not match old records.
        print(f"{FINGERPRINT_VERSION}:" + hashlib.sha256((fingerprint(nodes, elves) + flags).encode()).hexdigest())
        return
    files = set(ALWAYS)
    for obj in seen:
        files.update(sources_of(obj, root))
        # The module's build file decides its flags and definitions.
        module = os.path.relpath(obj, build).split("/CMakeFiles/")[0]
        files.add(os.path.join(module, "CMakeLists.txt"))
    print("\n".join(sorted(f for f in files if not f.startswith("build"))))


if __name__ == "__main__":
    main()
