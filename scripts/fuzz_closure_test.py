#!/usr/bin/env python3
"""scripts/fuzz_closure.py on a small tree compiled the way the fuzz build compiles (clang, ASan,
UBSan, libFuzzer coverage): what a harness can reach is in its closure, what a reached file's
unreached functions call is not.

    scripts/fuzz_closure_test.py CLANGXX      (ctest: tools.fuzz_closure)
"""
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fuzz_closure.py")
FLAGS = ["-std=c++20", "-O2", "-g", "-fsanitize=fuzzer-no-link,address,undefined", "-fno-omit-frame-pointer"]

SOURCES = {
    # Reached by the harness: a local function through a table of pointers, an inline header function
    # that calls into d.cc; Unused() is not reached, and it is all that calls c.cc and g.cc.
    "src/m/a.cc": """
        #include "e.h"
        int FromB(int);
        int CFunc(int);
        extern int g_value;
        namespace {
        int Local(int x) { return FromB(x) + 1; }
        int (*const kTable[])(int) = {&Local, nullptr};
        }
        int Read(int n) { return kTable[n & 0] ? kTable[n & 0](n) + Twice(n) : 0; }
        int Unused(int n) { return CFunc(n) + g_value; }
    """,
    "src/m/b.cc": "int FromB(int x) { return x * 3 + 1; }\n",
    # Uses the same inline function (its own weak copy): linked, never reached.
    "src/m/c.cc": '#include "e.h"\n#include "f.h"\nint CFunc(int x) { return Twice(x) + kF; }\n',
    "src/m/d.cc": "int HelperInD(int x) { return x ^ 0x5a; }\n",
    # A static initialiser runs whenever the object is linked: it counts.
    "src/m/g.cc": "int FromB(int);\nint g_value = FromB(2);\n",
    "src/m/e.h": "#pragma once\nint HelperInD(int);\ninline int Twice(int x) { return HelperInD(x) * 2; }\n",
    "src/m/f.h": "#pragma once\nconstexpr int kF = 4;\n",
    "src/m/CMakeLists.txt": "",
    "fuzz/json_reader_fuzzer.cc": """
        #include <cstddef>
        #include <cstdint>
        int Read(int);
        extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t n) { return Read(int(n)); }
    """,
}


class FuzzClosureTest(unittest.TestCase):
    clang = "clang++"

    def test_closure_is_what_the_harness_can_reach(self):
        with tempfile.TemporaryDirectory() as tmp:
            repo, build = os.path.join(tmp, "repo"), os.path.join(tmp, "build")
            for path, text in SOURCES.items():
                os.makedirs(os.path.dirname(os.path.join(repo, path)), exist_ok=True)
                with open(os.path.join(repo, path), "w") as f:
                    f.write(text)
            os.makedirs(build)
            with open(os.path.join(build, "CMakeCache.txt"), "w") as f:
                f.write(f"CMAKE_HOME_DIRECTORY:INTERNAL={repo}\n")
            objects = {f"src/m/{n}.cc": f"src/m/CMakeFiles/m.dir/{n}.cc.o" for n in "abcdg"}
            objects["fuzz/json_reader_fuzzer.cc"] = "fuzz/CMakeFiles/fuzz_json_x.dir/json_reader_fuzzer.cc.o"
            for source, obj in objects.items():
                out = os.path.join(build, obj)
                os.makedirs(os.path.dirname(out), exist_ok=True)
                subprocess.run([self.clang, *FLAGS, "-MD", "-MF", out + ".d", "-c", os.path.join(repo, source),
                                "-o", out], check=True)
            run = subprocess.run([sys.executable, SCRIPT, build, "fuzz_json_x"], capture_output=True, text=True)
            self.assertEqual(run.returncode, 0, run.stderr)
            closure = set(run.stdout.split())
            for reached in ["fuzz/json_reader_fuzzer.cc", "src/m/a.cc", "src/m/b.cc", "src/m/d.cc", "src/m/e.h",
                            "src/m/g.cc", "src/m/CMakeLists.txt"]:
                self.assertIn(reached, closure)
            self.assertNotIn("src/m/c.cc", closure)
            self.assertNotIn("src/m/f.h", closure)


if __name__ == "__main__":
    if len(sys.argv) > 1:
        FuzzClosureTest.clang = sys.argv.pop(1)
    unittest.main()
