#!/usr/bin/env python3
"""Tests scripts/check_layering.py on small temporary trees: it must pass a clean tree and
fail, naming file and line, on each kind of forbidden include."""

import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "check_layering.py")

TABLE = """# map
<!-- layering-table:begin -->
| folder | may include |
|---|---|
| `core` | |
| `frontend` | `core` |
| `factors` | `core` |
| `sim/terrain` | `core` |
| `sim/render` | `core`, `sim/terrain` |
| `sim` | `core`, `sim/terrain`, `sim/render` |
| `backend_ekf` | `core`, `factors` |
| `backend_sliding` | `core`, `factors` |
| `apps` | `*` |
| `bench` | `*`, `test/support` |
| `test` | `*`, `test/support` |
| `test/support` | `*` |
<!-- layering-table:end -->
"""

CLEAN = {
    "core/types.h": "#pragma once\n#include <vector>\n",
    "core/so3.cc": '#include "core/so3.h"\n#include "core/types.h"\n',
    "core/so3.h": "#pragma once\n",
    "frontend/tracker.cc": '#include "core/types.h"\n',
    "factors/imu.h": '#include "core/so3.h"\n',
    "sim/terrain/plane.h": '#include "core/types.h"\n',
    "sim/render/renderer.h": '#include "sim/terrain/plane.h"\n',
    "sim/simulation.h": '#include "sim/render/renderer.h"\n#include "sim/terrain/plane.h"\n',
    "backend_ekf/ekf.cc": '#include "factors/imu.h"\n#include "core/so3.h"\n',
    "apps/run.cc": '#include "backend_ekf/ekf.h"\n#include "apps/app_support.h"\n',
    "apps/app_support.h": "#pragma once\n",
    "bench/b.cc": '#include "test/support/images.h"\n#include "sim/simulation.h"\n',
    "test/support/images.h": '#include "core/types.h"\n',
    "test/factors/imu_test.cc": '#include "test/factors/motion.h"\n'
                                '#include "test/support/images.h"\n#include "factors/imu.h"\n',
    "test/factors/motion.h": "#pragma once\n",
    # A build tree is not a source folder.
    "build/CMakeCache.txt": "",
    "build/gen/bad.cc": '#include "test/factors/motion.h"\n',
}


class CheckLayeringTest(unittest.TestCase):
    def run_on(self, files, table=TABLE):
        with tempfile.TemporaryDirectory() as root:
            for path, text in files.items():
                os.makedirs(os.path.join(root, os.path.dirname(path)), exist_ok=True)
                with open(os.path.join(root, path), "w") as f:
                    f.write(text)
            os.makedirs(os.path.join(root, "docs"), exist_ok=True)
            with open(os.path.join(root, "docs", "architecture.md"), "w") as f:
                f.write(table)
            result = subprocess.run([sys.executable, SCRIPT, "--root", root],
                                    capture_output=True, text=True)
        return result.returncode, result.stdout

    def assert_rejects(self, path, text, expected_line):
        files = dict(CLEAN)
        files[path] = text
        code, out = self.run_on(files)
        self.assertEqual(code, 1, out)
        self.assertEqual(out.splitlines(), [expected_line], out)

    def test_clean_tree_passes(self):
        code, out = self.run_on(CLEAN)
        self.assertEqual((code, out), (0, ""))

    def test_frontend_may_not_include_factors(self):
        self.assert_rejects("frontend/tracker.cc", '#include "core/types.h"\n'
                            '#include "factors/imu.h"\n',
                            'frontend/tracker.cc:2: frontend may not include "factors/imu.h" '
                            '(factors)')

    def test_backend_may_not_include_other_backend(self):
        self.assert_rejects("backend_sliding/window.cc", '#include "backend_ekf/ekf.h"\n',
                            'backend_sliding/window.cc:1: backend_sliding may not include '
                            '"backend_ekf/ekf.h" (backend_ekf)')

    def test_sim_subfolders_are_one_way(self):
        self.assert_rejects("sim/terrain/plane.h", '\n#include "sim/render/renderer.h"\n',
                            'sim/terrain/plane.h:2: sim/terrain may not include '
                            '"sim/render/renderer.h" (sim/render)')

    def test_sim_subfolder_may_not_include_top_level(self):
        self.assert_rejects("sim/render/renderer.cc", '#include "sim/simulation.h"\n',
                            'sim/render/renderer.cc:1: sim/render may not include '
                            '"sim/simulation.h" (sim)')

    def test_bench_may_not_include_a_test_folder(self):
        self.assert_rejects("bench/b.cc", '#include "test/factors/motion.h"\n',
                            'bench/b.cc:1: bench may not include "test/factors/motion.h" (test)')

    def test_test_folder_may_not_include_another(self):
        self.assert_rejects("test/core/so3_test.cc", '#include "test/factors/motion.h"\n',
                            'test/core/so3_test.cc:1: test may not include '
                            '"test/factors/motion.h" (test)')

    def test_library_may_not_include_test_support(self):
        self.assert_rejects("core/so3.cc", '#include "test/support/images.h"\n',
                            'core/so3.cc:1: core may not include "test/support/images.h" '
                            '(test/support)')

    def test_include_outside_the_table(self):
        self.assert_rejects("core/so3.cc", '#include "core/so3.h"\n#  include "third/x.h"\n',
                            'core/so3.cc:2: "third/x.h" is not in a folder of the module '
                            'table (write includes from the repository root)')

    def test_folder_outside_the_table(self):
        self.assert_rejects("tools/t.cc", '#include "core/types.h"\n',
                            "tools/t.cc:1: folder tools is not in the module table")

    def test_missing_table_is_an_error(self):
        code, _ = self.run_on(CLEAN, table="# no table\n")
        self.assertEqual(code, 2)


if __name__ == "__main__":
    unittest.main()
