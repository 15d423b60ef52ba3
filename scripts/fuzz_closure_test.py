#!/usr/bin/env python3
"""scripts/fuzz_closure.py on a small tree compiled the way the fuzz build compiles (clang, ASan,
UBSan, libFuzzer coverage): what a harness can reach is in its closure, what a reached file's
unreached functions call is not; the fingerprint of the reachable code stays the same when only
unreached code or line numbers change or the tree is built in another directory, and changes with any reached instruction, constant, string
or structure layout.

    scripts/fuzz_closure_test.py CLANGXX      (ctest: tools.fuzz_closure)
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fuzz_closure.py")
FLAGS = ["-std=c++20", "-O2", "-g", "-fsanitize=fuzzer-no-link,address,undefined", "-fno-omit-frame-pointer"]
KEY = "a key longer than sixteen bytes"

SOURCES = {
    # Reached by the harness: a local function through a table of pointers, an inline header function
    # that calls into d.cc; Unused() is not reached, and it is all that calls c.cc and g.cc.
    "src/m/a.cc": """#include "e.h"
int FromB(int, const char*);
int CFunc(int);
extern int g_value;
namespace {
int Local(int x) { return FromB(x, "KEY") + 1; }
int (*const kTable[])(int) = {&Local, nullptr};
}
int Read(int n) { return kTable[n & 0] ? kTable[n & 0](n) + Twice(n) : 0; }
int Unused(int n) { return CFunc(n) + g_value; }
""".replace("KEY", KEY),
    "src/m/b.cc": """#include "e.h"
int FromB(int x, const char* s) { Pair p{x, s[x & 15], x + 1}; return Sum(&p) * 3 + 1; }
""",
    # Uses the same inline function (its own weak copy): linked, never reached.
    "src/m/c.cc": '#include "e.h"\n#include "f.h"\nint CFunc(int x) { return Twice(x) + kF; }\n',
    "src/m/d.cc": '#include "e.h"\nint HelperInD(int x) { return x ^ 0x5a; }\nint Sum(const Pair* p) { return p->first + p->second; }\n',
    # A static initialiser runs whenever the object is linked: it counts.
    "src/m/g.cc": 'int FromB(int, const char*);\nint g_value = FromB(2, "g");\n',
    "src/m/e.h": """#pragma once
struct Pair { int first; int second; int third; };
int Sum(const Pair* p);
int HelperInD(int);
inline int Twice(int x) { return HelperInD(x) * 2; }
""",
    "src/m/f.h": "#pragma once\nconstexpr int kF = 4;\n",
    "src/m/CMakeLists.txt": "",
    "fuzz/json_reader_fuzzer.cc": """#include <cstddef>
#include <cstdint>
int Read(int);
extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t n) { return Read(int(n)); }
""",
}
OBJECTS = {f"src/m/{n}.cc": f"src/m/CMakeFiles/m.dir/{n}.cc.o" for n in "abcdg"}
OBJECTS["fuzz/json_reader_fuzzer.cc"] = "fuzz/CMakeFiles/fuzz_json_x.dir/json_reader_fuzzer.cc.o"


class FuzzClosureTest(unittest.TestCase):
    clang = "clang++"

    def build(self, tmp, edits=None, where="tree"):
        """Writes SOURCES (with `edits`: path -> (old, new)) into tmp/where and compiles them there
        with absolute paths (as CMake does: the compiler writes them into the sanitizers' source
        locations); returns the build dir."""
        tree = os.path.join(tmp, where)
        shutil.rmtree(tree, ignore_errors=True)
        repo, build = os.path.join(tree, "repo"), os.path.join(tree, "build")
        for path, text in SOURCES.items():
            if edits and path in edits:
                old, new = edits[path]
                self.assertIn(old, text)
                text = text.replace(old, new)
            os.makedirs(os.path.dirname(os.path.join(repo, path)), exist_ok=True)
            with open(os.path.join(repo, path), "w") as f:
                f.write(text)
        os.makedirs(os.path.join(build, "fuzz", "CMakeFiles", "fuzz_json_x.dir"))
        with open(os.path.join(build, "CMakeCache.txt"), "w") as f:
            f.write(f"CMAKE_HOME_DIRECTORY:INTERNAL={repo}\n")
        with open(os.path.join(build, "fuzz", "CMakeFiles", "fuzz_json_x.dir", "link.txt"), "w") as f:
            f.write(f"clang++ -fsanitize=address,undefined -fsanitize=fuzzer {build}/fuzz/x.o -o fuzz_json_x\n")
        for source, obj in OBJECTS.items():
            out = os.path.join(build, obj)
            os.makedirs(os.path.dirname(out), exist_ok=True)
            subprocess.run([self.clang, *FLAGS, "-MD", "-MF", out + ".d", "-c", os.path.join(repo, source),
                            "-o", out], check=True)
        return build

    def run_script(self, *args):
        run = subprocess.run([sys.executable, SCRIPT, *args, "fuzz_json_x"], capture_output=True, text=True)
        self.assertEqual(run.returncode, 0, run.stderr)
        return run.stdout

    def test_closure_is_what_the_harness_can_reach(self):
        with tempfile.TemporaryDirectory() as tmp:
            closure = set(self.run_script(self.build(tmp)).split())
            for reached in ["fuzz/json_reader_fuzzer.cc", "src/m/a.cc", "src/m/b.cc", "src/m/d.cc", "src/m/e.h",
                            "src/m/g.cc", "src/m/CMakeLists.txt"]:
                self.assertIn(reached, closure)
            self.assertNotIn("src/m/c.cc", closure)
            self.assertNotIn("src/m/f.h", closure)

    def test_fingerprint_changes_exactly_with_the_reachable_code(self):
        with tempfile.TemporaryDirectory() as tmp:
            def fingerprint(edits=None):
                return self.run_script("--fingerprint", self.build(tmp, edits)).strip()

            base = fingerprint()
            self.assertRegex(base, "^[0-9]+:[0-9a-f]{64}$")
            # Unreached code edited, and every reached line of a.cc moved down by a new function.
            same = fingerprint({"src/m/c.cc": ("+ kF", "- kF * 7"),
                                "src/m/a.cc": ('#include "e.h"\n', '#include "e.h"\n\n\nint Spare(int x) { return x / 3; }\n')})
            self.assertEqual(same, base)
            # The same sources in another checkout (a fresh clone, another machine's path).
            self.assertEqual(self.run_script("--fingerprint", self.build(tmp, where="another/checkout")).strip(), base)
            changed = {
                "an instruction of a reached function": {"src/m/b.cc": ("* 3 + 1", "* 3 + 2")},
                "a string a reached function passes on, past its 16th byte": {"src/m/a.cc": ("bytes", "bytez")},
                "the layout of a structure that reached code reads": {"src/m/e.h": ("int first; int second;", "int first; int pad; int second;")},
                "the inline header function": {"src/m/e.h": ("HelperInD(x) * 2", "HelperInD(x) * 4")},
            }
            for what, edits in changed.items():
                self.assertNotEqual(fingerprint(edits), base, what)


if __name__ == "__main__":
    if len(sys.argv) > 1:
        FuzzClosureTest.clang = sys.argv.pop(1)
    unittest.main()
