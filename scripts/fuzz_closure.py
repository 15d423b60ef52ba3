#!/usr/bin/env python3
"""The repository files that decide what one fuzz harness can run, from a built tree.

Paths are relative to the source tree the build was configured from.

    scripts/fuzz_closure.py BUILD_DIR HARNESS      one path per line, relative to the repository

Starting from the harness's own object file, follows every undefined symbol to the library object
files that define it (transitively: the link closure at object-file granularity, as a static link
would pull them in), then lists the sources of those objects and every repository header they
include (the compiler's depfiles, *.o.d), plus the build files of the harness. Code outside this
closure (a solver the readers never call) cannot change what the harness executes, so
scripts/fuzz_campaign.sh counts the CPU time of a chunk run at an earlier commit when none of
these files changed since. Needs `nm` (binutils).
"""
import collections
import os
import subprocess
import sys

# Which object file holds each harness's LLVMFuzzerTestOneInput (see fuzz/CMakeLists.txt).
HARNESS_OBJECTS = {
    "fuzz_json_": "fuzz/CMakeFiles/fuzz_json_reader.dir/json_reader_fuzzer.cc.o",
    "fuzz_text_": "fuzz/CMakeFiles/fuzz_text_reader.dir/text_reader_fuzzer.cc.o",
    "fuzz_image": "fuzz/CMakeFiles/fuzz_image.dir/image_reader_fuzzer.cc.o",
}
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
    if len(sys.argv) != 3:
        fail("usage: fuzz_closure.py BUILD_DIR HARNESS")
    build, harness = os.path.realpath(sys.argv[1]), sys.argv[2]
    root = source_dir(build)
    start = next((o for p, o in HARNESS_OBJECTS.items() if harness.startswith(p)), None)
    if start is None:
        fail(f"unknown harness '{harness}'")
    start = os.path.join(build, start)
    if not os.path.exists(start):
        fail(f"no object {start}: build the harnesses first (scripts/sanitize.sh --readers)")
    objects = library_objects(build) + [start]
    strong, weak, undefined = symbols(objects)
    seen, todo = {start}, [start]
    while todo:
        obj = todo.pop()
        for name in undefined.get(obj, ()):
            for definer in strong.get(name) or weak.get(name, []):
                if definer not in seen:
                    seen.add(definer)
                    todo.append(definer)
    files = set(ALWAYS)
    for obj in seen:
        files.update(sources_of(obj, root))
        # The module's build file decides its flags and definitions.
        module = os.path.relpath(obj, build).split("/CMakeFiles/")[0]
        files.add(os.path.join(module, "CMakeLists.txt"))
    print("\n".join(sorted(f for f in files if not f.startswith("build"))))


if __name__ == "__main__":
    main()
