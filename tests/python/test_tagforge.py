"""Tests of the tagforge Python module (ctest: tagforge_python).

Run by ctest with the interpreter the module was built for and PYTHONPATH=build/python;
TAGFORGE_SOURCE_DIR names the source tree (examples) and TAGFORGE_CLI the command, whose
outputs the module must reproduce: the same RCS map files, the same design, checks and readouts.
"""
import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import tagforge as tf

SOURCE = os.environ.get("TAGFORGE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("TAGFORGE_CLI", "")
EXAMPLES = os.path.join(SOURCE, "examples")
C = 299792458.0


def example(name):
    return os.path.join(EXAMPLES, name)


def run_cli(*args, expect=0):
    p = subprocess.run([CLI, "-q", *args], capture_output=True, text=True)
    if p.returncode != expect:
        raise AssertionError(f"tagforge {' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stderr}")
    return p


def cli_json(*args, expect=0):
    return json.loads(run_cli(*args, "--json", expect=expect).stdout)


class CliRun:
    """`tagforge ARGS --json` started now, read by result(): the CLI and the module then share the cores."""

    def __init__(self, *args):
        self.args = args
        self.proc = subprocess.Popen([CLI, "-q", *args, "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True)

    def result(self):
        out, err = self.proc.communicate()
        if self.proc.returncode != 0:
            raise AssertionError(f"tagforge {' '.join(self.args)}: exit {self.proc.returncode}\n{err}")
        return json.loads(out)


class TempDirTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="tagforge_py_")
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp, name)

    def assertSameNumbers(self, got, want, path="", rel=0.0):
        """Recursive equality of JSON-like values; floats to rel (0: exact)."""
        if isinstance(want, dict):
            self.assertIsInstance(got, dict, path)
            for k, v in want.items():
                self.assertIn(k, got, f"{path}/{k} missing")
                self.assertSameNumbers(got[k], v, f"{path}/{k}", rel)
        elif isinstance(want, list):
            got = list(got)
            self.assertEqual(len(got), len(want), f"{path}: lengths")
            for i, (g, w) in enumerate(zip(got, want)):
                self.assertSameNumbers(g, w, f"{path}/{i}", rel)
        elif isinstance(want, float) and not isinstance(want, bool):
            self.assertTrue(math.isclose(float(got), want, rel_tol=rel, abs_tol=0.0) or float(got) == want,
                            f"{path}: got {got!r}, want {want!r} (rel {rel})")
        else:
            self.assertEqual(got, want, path)


class MeshTest(TempDirTest):
    def test_plate_spec_gives_arrays(self):
        m = tf.build_mesh({"type": "plate", "width": "120 mm", "height": "80 mm"})
        v, f = m.vertices, m.faces
        self.assertEqual(v.shape, (m.num_vertices, 3))
        self.assertEqual(f.shape, (m.num_faces, 3))
        self.assertEqual(v.dtype, np.float64)
        self.assertTrue((f < m.num_vertices).all())
        self.assertAlmostEqual(m.area_m2, 0.12 * 0.08, places=12)
        np.testing.assert_allclose(m.bbox, [[-0.06, -0.04, 0], [0.06, 0.04, 0]], atol=1e-12)
        # The plate faces +z: every normal is (0, 0, 1).
        np.testing.assert_allclose(m.normals, np.tile([0, 0, 1.0], (m.num_faces, 1)), atol=1e-12)
        self.assertEqual(len(m.labels), m.num_faces)

    def test_tag_spec_parts_match_cli_info(self):
        spec = example("millisign_8bit.json")
        m = tf.build_mesh(spec)
        parts = {p["name"]: p for p in m.parts()}
        self.assertEqual(sorted(set(m.labels)), sorted(parts))
        self.assertEqual(sum(p["triangles"] for p in parts.values()), m.num_faces)
        self.assertAlmostEqual(sum(p["area_m2"] for p in parts.values()), m.area_m2, delta=1e-12 * m.area_m2)
        # part_ids index part_names
        names = m.part_names
        self.assertEqual([names[i] for i in m.part_ids[:50]], m.labels[:50])
        if CLI:
            info = cli_json("info", spec)
            self.assertEqual(info["triangles"], m.num_faces, info)

    def test_mesh_from_arrays_round_trip(self):
        v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float) * 0.05
        f = np.array([[0, 1, 2], [0, 2, 3]])
        m = tf.Mesh(v, f, parts=["a", "b"])
        np.testing.assert_array_equal(m.vertices, v)
        np.testing.assert_array_equal(m.faces, f)
        self.assertEqual(m.labels, ["a", "b"])
        self.assertAlmostEqual(m.area_m2, 0.0025, places=14)
        out = self.path("sq.obj")
        m.write(out, units="mm")
        back = tf.read_mesh(out, units="mm")
        self.assertAlmostEqual(back.area_m2, m.area_m2, places=12)

    def test_fabrication_solid(self):
        spec = {"type": "plate", "width": "50 mm", "height": "40 mm"}
        solid, report = tf.build_solid(spec)
        self.assertTrue(solid.is_closed)
        self.assertTrue(report["closed"] and report["manifold"] and not report["self_intersecting"])
        self.assertAlmostEqual(report["volume_m3"], solid.signed_volume_m3, delta=1e-9 * report["volume_m3"])
        # 50 x 40 mm plate on its default 2 mm base: 4 cm^3 of aluminium.
        self.assertAlmostEqual(report["volume_m3"], 0.05 * 0.04 * 0.002, delta=1e-9 * 4e-6)
        self.assertAlmostEqual(report["mass_kg"], report["volume_m3"] * 2700.0, delta=1e-9)
        if CLI:
            path = self.path("plate.json")
            with open(path, "w") as fh:
                json.dump(spec, fh)
            info = cli_json("mesh", path, "--solid", "-o", self.path("plate.stl"))
            self.assertEqual(info["triangles"], solid.num_faces)
            self.assertSameNumbers(report["volume_m3"], info["volume_m3"], "volume_m3", rel=1e-12)

    def test_bad_arrays_are_input_errors(self):
        v = np.zeros((3, 3))
        with self.assertRaises(tf.InputError) as cm:
            tf.Mesh(v, np.array([[0, 1, 3]]))
        self.assertEqual(cm.exception.file, "faces")
        self.assertEqual(cm.exception.pointer, "/0/2")
        self.assertIn("out of range", str(cm.exception))
        with self.assertRaises(ValueError):  # InputError is a ValueError
            tf.Mesh(np.zeros((3, 2)), np.array([[0, 1, 2]]))


class ErrorTest(TempDirTest):
    def test_same_message_as_cli(self):
        bad = self.path("bad.json")
        with open(bad, "w") as fh:
            json.dump({"type": "plate", "width": "10 mm", "height": "10 mm", "colour": "red"}, fh)
        with self.assertRaises(tf.InputError) as cm:
            tf.build_mesh(bad)
        e = cm.exception
        self.assertEqual((e.file, e.pointer), (bad, "/colour"))
        self.assertEqual(str(e), f"{e.file}: {e.pointer}: {e.message}")
        if CLI:
            p = run_cli("mesh", bad, "-o", self.path("x.stl"), expect=2)
            self.assertEqual(p.stderr.strip(), "error: " + str(e))
            self.assertFalse(os.path.exists(self.path("x.stl")))

    def test_internal_error_is_runtime_error(self):
        tf._internal_error_for_tests(2, 2)
        with self.assertRaises(RuntimeError) as cm:
            tf._internal_error_for_tests(1, 2)
        self.assertNotIsInstance(cm.exception, ValueError)
        self.assertIn("check failed: a == b (1 vs 2)", str(cm.exception))

    def test_empty_mesh_is_input_error(self):
        empty = tf.Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
        with self.assertRaises(tf.InputError) as cm:
            tf.rcs(empty, 79e9, 0)
        self.assertEqual(str(cm.exception), "<mesh>: the geometry has no faces")

    def test_dict_input_names_the_pointer(self):
        with self.assertRaises(tf.InputError) as cm:
            tf.design({"radar": {"preset": "ti-iwr1443"}, "payload": "101"})
        self.assertEqual(cm.exception.file, "<requirements>")
        self.assertTrue(cm.exception.pointer.startswith("/"), cm.exception.pointer)

    def test_bad_arguments(self):
        m = tf.build_mesh({"type": "plate", "width": 0.05, "height": 0.05})
        with self.assertRaises(tf.InputError) as cm:
            tf.rcs(m, freq_hz="79 parsecs", theta_deg=0)
        self.assertEqual(cm.exception.file, "freq_hz")
        with self.assertRaises(tf.InputError):
            tf.rcs(m, 79e9, theta_deg=200)
        with self.assertRaises(tf.InputError):
            tf.rcs(m, 79e9, 0, pols="XY")
        with self.assertRaises(tf.InputError):
            tf.rcs(m, 79e9, 0, output=self.path("map.txt"))
        r = tf.rcs(m, 79e9, [0, 10], method="po", pols="VV")
        with self.assertRaises(tf.InputError) as cm:
            r.interpolate_rcs(79e9, 20, 0)
        self.assertIn("theta", str(cm.exception))
        with self.assertRaises(tf.InputError) as cm:
            r.interpolate_rcs(79e9, 5, 0, "QQ")
        self.assertEqual(cm.exception.file, "pol")

    def test_non_finite_angles_and_folders_are_input_errors(self):
        # [ux] 6: NaN angles returned -300 dBsm (and with output= an internal error); the CLI refuses them.
        m = tf.build_mesh({"type": "plate", "width": 0.05, "height": 0.05})
        for bad in (np.array([45.0, np.nan]), [0.0, float("inf")]):
            with self.assertRaises(tf.InputError) as cm:
                tf.rcs(m, 79e9, theta_deg=bad, method="po", pols="VV")
            self.assertEqual(cm.exception.file, "theta_deg")
            self.assertIn("not finite", str(cm.exception))
        with self.assertRaises(tf.InputError) as cm:
            tf.rcs(m, 79e9, 0, phi_deg=[np.nan], method="po", pols="VV", output=self.path("m.csv"))
        self.assertEqual(cm.exception.file, "phi_deg")
        self.assertFalse(os.path.exists(self.path("m.csv")))
        os.mkdir(self.path("adir.csv"))
        with self.assertRaises(tf.InputError) as cm:
            tf.rcs(m, 79e9, 0, method="po", pols="VV", output=self.path("adir.csv"))
        self.assertIn("is a folder", str(cm.exception))

    def test_angles_in_any_order(self):
        # [ux] 2: a list out of order is a valid request, computed in ascending order.
        m = tf.build_mesh({"type": "plate", "width": 0.05, "height": 0.05})
        r = tf.rcs(m, 79e9, [10.0, 0.0, 5.0], method="po", pols="VV")
        np.testing.assert_array_equal(r.theta_deg, [0, 5, 10])
        ref = tf.rcs(m, 79e9, [0.0, 5.0, 10.0], method="po", pols="VV")
        np.testing.assert_array_equal(r.s, ref.s)


class RcsTest(TempDirTest):
    def test_plate_po_matches_closed_form(self):
        a, f = 0.1, 10e9
        lam = C / f
        m = tf.build_mesh({"type": "plate", "width": a, "height": a})
        r = tf.rcs(m, f, [0.0, 3.0, 6.0], pols=["VV", "HH"], method="po")
        self.assertEqual(r.s.shape, (1, 3, 1, 2))
        self.assertEqual(r.pols, ["VV", "HH"])
        np.testing.assert_array_equal(r.theta_deg, [0, 3, 6])
        k = 2 * math.pi / lam
        for i, th in enumerate(np.radians([0.0, 3.0, 6.0])):
            x = k * a * math.sin(th)
            sinc = 1.0 if x == 0 else math.sin(x) / x
            want = 4 * math.pi * a**4 / lam**2 * math.cos(th) ** 2 * sinc**2
            for p in range(2):
                got = r.rcs_m2[0, i, 0, p]
                self.assertLess(abs(got - want) / want, 1e-3, f"theta {math.degrees(th)} pol {p}: {got} vs {want}")
        np.testing.assert_allclose(r.rcs_m2, np.abs(r.s) ** 2, rtol=1e-15)
        np.testing.assert_allclose(r.rcs_dbsm, 10 * np.log10(r.rcs_m2), rtol=1e-12)

    @unittest.skipUnless(CLI, "TAGFORGE_CLI not set")
    def test_files_equal_the_cli(self):
        spec = example("cr_millisign.json")
        grid = dict(theta="0:30:15", phi="0,20", freq="77GHz,79GHz")
        a, b = self.path("cli.csv"), self.path("py.csv")
        run_cli("rcs", spec, "--freq", grid["freq"], "--theta", grid["theta"], "--phi", grid["phi"],
                "--pol", "VV,HV", "--rays-per-lambda", "4", "-o", a)
        r = tf.rcs(spec, grid["freq"], grid["theta"], grid["phi"], pols="VV,HV", rays_per_lambda=4, output=b,
                   threads=1)
        with open(a, "rb") as fa, open(b, "rb") as fb:
            self.assertEqual(fa.read(), fb.read(), "CSV bytes differ between the CLI and tagforge.rcs")
        with open(a[:-4] + ".json") as fa, open(b[:-4] + ".json") as fb:
            ja, jb = json.load(fa), json.load(fb)
        for j in (ja, jb):
            j.pop("wall_time_s")
        self.assertEqual(ja, jb)
        # The numpy samples are the CSV's, in frequency x theta x phi x pol order.
        rows = np.genfromtxt(a, delimiter=",", names=True, dtype=None, encoding="utf-8")
        s = np.array([complex(x["s_re"], x["s_im"]) for x in rows]).reshape(r.s.shape)
        np.testing.assert_allclose(r.s, s, rtol=1e-9, atol=1e-15)
        back = tf.read_rcs_map(b)
        np.testing.assert_array_equal(back.s, s)
        self.assertEqual(back.meta["input_sha256"], r.meta["input_sha256"])
        self.assertEqual(r.meta["extra"]["directions"], 3 * 2)
        # Interpolation at a grid point returns the sample.
        self.assertAlmostEqual(back.interpolate_rcs(79e9, 15, 20, "VV"), float(np.abs(s[1, 1, 1, 0]) ** 2),
                               delta=1e-9 * float(np.abs(s[1, 1, 1, 0]) ** 2))

    def test_thread_count_does_not_change_the_map(self):
        spec = {"type": "trihedral", "a1": "20 mm", "a2": "20 mm", "a3": "20 mm", "faces": "triangular"}
        one = tf.rcs(spec, 79e9, [10, 30, 50], [0, 45], pols="VV", rays_per_lambda=3, threads=1)
        two = tf.rcs(spec, 79e9, [10, 30, 50], [0, 45], pols="VV", rays_per_lambda=3, threads=2)
        np.testing.assert_array_equal(one.s, two.s)

    @unittest.skipUnless(CLI, "TAGFORGE_CLI not set")
    def test_modulated_return_equals_the_cli(self):
        """modulator_state="modulated": (s0 - s1)/2, the same map as `tagforge rcs --modulator-state modulated`."""
        spec = example("hawkeye_vaa_4x4.json")
        a, b = self.path("cli.csv"), self.path("py.csv")
        run_cli("rcs", spec, "--freq", "24.125GHz", "--theta", "0:40:20", "--phi", "0,90", "--modulator-state", "modulated",
                "-o", a)
        m = tf.rcs(spec, 24.125e9, "0:40:20", [0, 90], modulator_state="modulated", output=b, threads=1)
        with open(a, "rb") as fa, open(b, "rb") as fb:
            self.assertEqual(fa.read(), fb.read(), "CSV bytes differ between the CLI and tagforge.rcs")
        self.assertEqual(m.meta["extra"]["modulator_state"], "modulated")
        s0 = tf.rcs(spec, 24.125e9, "0:40:20", [0, 90], modulator_state=0, rays_per_lambda=4)
        s1 = tf.rcs(spec, 24.125e9, "0:40:20", [0, 90], modulator_state=1, rays_per_lambda=4)
        scale = np.abs(s0.s) + np.abs(s1.s)
        self.assertTrue(np.all(np.abs(m.s - 0.5 * (s0.s - s1.s)) <= 1e-9 * scale + 1e-15))
        np.testing.assert_array_equal(tf.rcs(spec, 24.125e9, 20, modulator_state=np.int64(1), structural=False).s,
                                      tf.rcs(spec, 24.125e9, 20, modulator_state="1", structural=False).s)
        for bad in (2, "both", 1.5, True):
            with self.assertRaises(tf.InputError) as cm:
                tf.rcs(spec, 24.125e9, 0, modulator_state=bad)
            self.assertEqual(cm.exception.file, "modulator_state")
        with self.assertRaises(tf.InputError) as cm:
            tf.rcs(example("cr_millisign.json"), 79e9, 0, modulator_state=1)
        self.assertIn("needs the Van Atta model", str(cm.exception))



class DesignTest(TempDirTest):
    @classmethod
    def setUpClass(cls):
        # One design run (a few seconds of SBR) shared by the tests of this class.
        cls._outdir = tempfile.TemporaryDirectory(prefix="tagforge_py_design_")
        cls.outdir = os.path.join(cls._outdir.name, "d")
        cls.cli_out = os.path.join(cls._outdir.name, "cli")
        cli = CliRun("design", example("requirements_pass.json"), "-o", cls.cli_out) if CLI else None
        cls.design = tf.design(example("requirements_pass.json"), output_dir=cls.outdir)
        cls.cli_design = cli.result() if cli else None

    @classmethod
    def tearDownClass(cls):
        cls._outdir.cleanup()

    @unittest.skipUnless(CLI, "TAGFORGE_CLI not set")
    def test_design_and_check_equal_the_cli(self):
        out = self.cli_out
        want = self.cli_design
        d = self.design
        for k in ("a1_m", "a2_m", "a3_m", "s1", "tilt_deg", "d_x_m", "n_y", "p_y_m", "bits", "footprint_m",
                  "height_m", "predicted_range_m", "warnings"):
            self.assertSameNumbers(d[k], want[k], k)
        self.assertEqual(d["spec"]["type"], "cr_array_tag")
        self.assertIn("cr_size", d["tradeoff"])
        # output_dir holds the CLI's files: equal bytes, up to the timings.
        def files(root):
            return sorted(os.path.relpath(os.path.join(dp, f), root) for dp, _, fs in os.walk(root) for f in fs)
        self.assertEqual(files(self.outdir), files(out))
        self.assertIn("report.html", files(out))
        for name in files(out):
            with open(os.path.join(out, name), "rb") as fa, open(os.path.join(self.outdir, name), "rb") as fb:
                a, b = fa.read(), fb.read()
            if name == "report.html":
                # names its own folder
                a = a.replace(out.encode(), b"OUT")
                b = b.replace(self.outdir.encode(), b"OUT")
                self.assertEqual(a, b, name)
            elif name in ("design.json", "tag_rcs.json", "cr_rcs.json") or name.startswith("s1_sweep" + os.sep) and name.endswith(".json"):
                ja, jb = json.loads(a), json.loads(b)
                for j in (ja, jb):
                    j.pop("wall_time_s", None)
                    j.get("evidence", {}).pop("seconds", None)
                if name == "tag_rcs.json":  # the input path names each run's own folder
                    self.assertEqual(ja.pop("input"), os.path.join(out, "tag.json"))
                    self.assertEqual(jb.pop("input"), os.path.join(self.outdir, "tag.json"))
                self.assertEqual(ja, jb, name)
            elif name == "tag_solid_mm.stl":
                # CGAL's union lists its faces in a run-dependent order (two CLI runs differ too):
                # the same solid, not the same bytes.
                ma, mb = tf.read_mesh(os.path.join(out, name), "mm"), tf.read_mesh(os.path.join(self.outdir, name), "mm")
                self.assertEqual((ma.num_vertices, ma.num_faces), (mb.num_vertices, mb.num_faces))
                self.assertAlmostEqual(ma.area_m2, mb.area_m2, delta=1e-9 * ma.area_m2)
                self.assertAlmostEqual(ma.signed_volume_m3, mb.signed_volume_m3, delta=1e-9 * ma.signed_volume_m3)
                np.testing.assert_allclose(ma.bbox, mb.bbox, rtol=0, atol=1e-9)
            else:
                self.assertEqual(a, b, name)
        # The dict checks like the file the CLI wrote.
        cli = CliRun("check", os.path.join(out, "design.json"))
        got = tf.check(d)
        ref = cli.result()
        self.assertEqual(got["pass"], ref["pass"])
        self.assertEqual([r["id"] for r in got["rules"]], [r["id"] for r in ref["rules"]])
        for g, w in zip(got["rules"], ref["rules"]):
            self.assertEqual(g["pass"], w["pass"], g["id"])
            self.assertSameNumbers(g["value"], w["value"], g["id"] + "/value", rel=1e-12)
            self.assertEqual(g["message"], w["message"])
        self.assertTrue(got["pass"])

    def test_check_flags_a_failing_design(self):
        # Shrinking the footprint limit below the design's own footprint must fail that rule only.
        with open(example("requirements_pass.json")) as fh:
            req = json.load(fh)
        d = self.design
        fx, fy = d["footprint_m"]
        req["fabrication"]["max_footprint"] = [fx * 0.5, fy]
        res = tf.check(d, requirements=req, run_em=False, run_solid=False, run_readout=False)
        self.assertFalse(res["pass"])
        failed = [r["id"] for r in res["rules"] if not r["pass"]]
        self.assertEqual(failed, ["footprint"], res["rules"])


class ReadoutTest(TempDirTest):
    @unittest.skipUnless(CLI, "TAGFORGE_CLI not set")
    def test_slant_equals_the_cli(self):
        tag = example("millisign_8bit.json")
        # 5 m: with the calibrated preset the tag as built misreads bit 1 at 3 m, 40 deg (docs/readout.md)
        cli = CliRun("readout", "slant", tag, "--at", "5,40,0", "--frames", "2", "--seed", "7", "--rays-per-lambda", "4")
        got = tf.readout_slant(tag, at=(5, 40, 0), frames=2, seed=7, rays_per_lambda=4)
        want = cli.result()
        self.assertSameNumbers(got, want)
        self.assertEqual(got["decoded"], got["expected"])
        self.assertEqual(got["cloud"].shape[1], len(got["cloud_columns"]))
        self.assertGreater(got["cloud"].shape[0], 0)

    @unittest.skipUnless(CLI, "TAGFORGE_CLI not set")
    def test_fsk_equals_the_cli(self):
        sc = {"radar": {"preset": "tinyrad-outdoor", "chirps": 64, "boresight": [1, 0, 0], "array_axis": [0, 1, 0]},
              "mode": "range",
              "tag_grid": {"nx": 3, "ny": 1, "x": ["20 m", "60 m"], "y": [0, 0], "z": 0, "fm": ["40 kHz", "60 kHz"],
                           "rcs": "0 dBsm"},
              "clutter": [{"position": ["35 m", "2 m", 0], "rcs": "20 dBsm"}]}
        path = self.path("fsk.json")
        with open(path, "w") as fh:
            json.dump(sc, fh)
        cli = CliRun("readout", "fsk", path, "--seed", "3")
        got = tf.readout_fsk(sc, seed=3)
        want = cli.result()
        for k in ("seconds", "synthesis_seconds"):
            want.pop(k)
        self.assertSameNumbers(got, want)
        self.assertEqual(got["detected"], 3)
        self.assertLess(got["median_error_m"], 0.05)

    @unittest.skipUnless(CLI, "TAGFORGE_CLI not set")
    def test_sar_equals_the_cli(self):
        sc = example("sar_fig2a.json")
        img = self.path("img.csv")
        want = cli_json("readout", "sar", sc, "--image", img)
        got = tf.readout_sar(sc, image=True)
        want.pop("seconds")
        self.assertSameNumbers(got, want)
        rows = np.loadtxt(img, delimiter=",", skiprows=1)
        np.testing.assert_allclose(got["image"], rows, rtol=1e-5, atol=1e-6)  # CSV keeps 6 digits
        self.assertTrue(got["pass"])


if __name__ == "__main__":
    unittest.main()
