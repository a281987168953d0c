# %% [markdown]
# # tagforge from Python: a MilliSign tag, end to end
#
# Notebook-style script (cells marked `# %%`, as Jupyter/VS Code read them); run it as
#     PYTHONPATH=build/python /usr/bin/python3 examples/python/tag_walkthrough.py
# from the source tree after building (`cmake --build build --target tagforge_python`).
# Every step is the same library code as the `tagforge` command; files it writes are the CLI's.

# %%
import os
import tempfile

import numpy as np

import tagforge as tf

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.join(HERE, "..")
out = tempfile.mkdtemp(prefix="tagforge_walkthrough_")
print("tagforge", tf.__version__, "->", out)

# %% [markdown]
# ## 1. Geometry: a spec becomes numpy arrays
# A spec is a dict (or a path to a .json spec). Vertices are metres, faces index them, and every
# face carries a part label ("bit3/row5/face2", "base", ...).

# %%
tag = tf.build_mesh(os.path.join(EXAMPLES, "millisign_8bit.json"))
print(tag)
print("vertices", tag.vertices.shape, "faces", tag.faces.shape, "area %.4f m^2" % tag.area_m2)
print("parts:", ", ".join(p["name"] for p in tag.parts()[:5]), "...")

# %% [markdown]
# ## 2. RCS: a plate against 4 pi A^2 / lambda^2
# `tf.rcs` takes numbers (Hz, degrees) or the CLI's grid strings ("79GHz", "0:10:1").

# %%
a, f = 0.1, 10e9
lam = 299792458.0 / f
plate = tf.build_mesh({"type": "plate", "width": a, "height": a})
m = tf.rcs(plate, f, "0:10:1", pols="VV", method="po")
print("normal incidence: %.4f m^2 (closed form %.4f m^2)" % (m.rcs_m2[0, 0, 0, 0], 4 * np.pi * a**4 / lam**2))
print("pattern (dBsm):", np.round(m.rcs_dbsm[0, :, 0, 0], 2))

# %% [markdown]
# ## 3. The mounted corner reflector's map, written like `tagforge rcs -o`
# The CSV and its JSON sidecar are byte-for-byte the CLI's (except the wall time).

# %%
cr = tf.rcs(os.path.join(EXAMPLES, "cr_millisign.json"), "79GHz", "0:60:5", "0", pols="VV", rays_per_lambda=6,
            output=os.path.join(out, "cr_rcs.csv"))
print(cr, "peak %.2f dBsm at theta %g deg" % (cr.rcs_dbsm.max(), cr.theta_deg[np.argmax(cr.rcs_dbsm[0, :, 0, 0])]))
print(sorted(os.listdir(out)))

# %% [markdown]
# ## 4. Design from requirements, then the design rules

# %%
design = tf.design(os.path.join(EXAMPLES, "requirements_pass.json"), output_dir=os.path.join(out, "design"))
print("a1 = %.1f mm, s1 = %g, d_x = %.1f mm, n_y = %d, bits %s, predicted range %.2f m"
      % (design["a1_m"] * 1e3, design["s1"], design["d_x_m"] * 1e3, design["n_y"], design["bits"],
         design["predicted_range_m"]))
checks = tf.check(design, run_readout=False)
for rule in checks["rules"]:
    print("  %-4s %-16s %s" % ("ok" if rule["pass"] else "FAIL", rule["id"], rule["message"]))

# %% [markdown]
# ## 5. Readouts: the slant-range radar, Hawkeye FSK ranging, UHF-RFID SAR

# %%
slant = tf.readout_slant(design, at=(3.0, 40.0, 0.0), frames=4, rays_per_lambda=6)
print("slant: decoded %s (expected %s), detection rate %.2f, SNR %.1f dB"
      % (slant["decoded"], slant["expected"], slant["detection_rate"], slant["snr_db"]))

# %%
try:
    tf.readout_fsk({"radar": {"preset": "no-such-radar"}, "tag_grid": {}})
except tf.InputError as e:  # a ValueError with the CLI's message
    print("InputError:", e, "| pointer", e.pointer)

# %%
sar = tf.readout_sar(os.path.join(EXAMPLES, "sar_fig2a.json"), image=True)
best = sar["image"][np.argmax(sar["image"][:, -1])]
print("sar: tag at", sar["tags"][0]["estimate_m"], "error %.3f m; image peak at" % sar["tags"][0]["error_m"], best[:-1])
