#!/usr/bin/env python3
"""Unit test of the layering checker: a small tree with one good include of every kind passes,
and each kind of bad include (up, sideways, skipping the API, not a file) is reported with its
file and line. Run by ctest (layering_checker); plain unittest, no third-party packages."""

import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_layers  # noqa: E402


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)


GOOD = {
    "framebuffer/enums.hpp": "#pragma once\n",
    "framebuffer/buffers.hpp": '#include "framebuffer/enums.hpp"\n',
    "raster/setup.hpp": '#include "framebuffer/buffers.hpp"\n',
    "pipeline/context.hpp": '#include "raster/setup.hpp"\n',
    "pipeline/api.hpp": '#include "pipeline/context.hpp"\n',
    "techniques/shadow.hpp": '#include "pipeline/api.hpp"\n#include <vector>\n',
    "scenes/scene.hpp": '#include "pipeline/api.hpp"\n',
    "io/image.hpp": '#include "pipeline/api.hpp"\n',
    "techniques/frame/frame.hpp": '#include "techniques/shadow.hpp"\n#include "scenes/scene.hpp"\n#include "io/image.hpp"\n',
    "bench/studies/sweep.cpp": '#include "techniques/frame/frame.hpp"\n',
    "tools/onyx.cpp": '#include "bench/studies/sweep.cpp"\n#include "pipeline/api.hpp"\n',
    "tests/units_test.cpp": '#include "framebuffer/buffers.hpp"\n#include "tools/onyx.cpp"\n',
}


class CheckLayers(unittest.TestCase):
    def tree(self, extra):
        d = tempfile.TemporaryDirectory()
        self.addCleanup(d.cleanup)
        for rel, text in {**GOOD, **extra}.items():
            write(d.name, rel, text)
        return d.name

    def problems(self, extra):
        return check_layers.check_tree(self.tree(extra))

    def test_good_tree_passes(self):
        self.assertEqual(self.problems({}), [])
        self.assertEqual(check_layers.main(["check_layers", self.tree({})]), 0)

    def test_include_pointing_up_fails(self):
        p = self.problems({"raster/clip.hpp": '#include "framebuffer/enums.hpp"\n#include "pipeline/context.hpp"\n'})
        self.assertEqual(len(p), 1)
        self.assertEqual(p[0][:2], ("raster/clip.hpp", 2))
        self.assertIn("points up", p[0][2])
        self.assertEqual(check_layers.main(["check_layers", self.tree({"raster/clip.hpp": '#include "pipeline/context.hpp"\n'})]), 1)

    def test_technique_including_a_unit_skips_the_api(self):
        p = self.problems({"techniques/bad.cpp": '#include "pipeline/api.hpp"\n#include "framebuffer/buffers.hpp"\n'})
        self.assertEqual(len(p), 1)
        self.assertEqual(p[0][:2], ("techniques/bad.cpp", 2))
        self.assertIn("skips the API", p[0][2])

    def test_frame_including_context_directly_skips_the_api(self):
        p = self.problems({"techniques/frame/x.cpp": '#include "pipeline/context.hpp"\n'})
        self.assertEqual([q[:2] for q in p], [("techniques/frame/x.cpp", 1)])

    def test_technique_including_the_frame_points_up(self):
        p = self.problems({"techniques/bad.hpp": '#include "techniques/frame/frame.hpp"\n'})
        self.assertEqual(len(p), 1)
        self.assertIn("points up", p[0][2])

    def test_sideways_between_techniques_and_scenes(self):
        p = self.problems({"scenes/bad.cpp": '#include "techniques/shadow.hpp"\n'})
        self.assertEqual(len(p), 1)
        self.assertIn("sideways", p[0][2])

    def test_nothing_outside_tools_includes_tools(self):
        p = self.problems({"bench/studies/bad.cpp": '#include "tools/onyx.cpp"\n'})
        self.assertEqual(len(p), 1)
        self.assertIn("points up", p[0][2])

    def test_include_of_a_missing_file_fails(self):
        p = self.problems({"io/bad.cpp": '#include "image.hpp"\n'})
        self.assertEqual(len(p), 1)
        self.assertIn("not a file of the tree", p[0][2])

    def test_tests_may_include_anything(self):
        self.assertEqual(self.problems({"tests/x_test.cpp": '#include "raster/setup.hpp"\n#include "tools/onyx.cpp"\n'}), [])


if __name__ == "__main__":
    unittest.main()
