# %% [markdown]
# # A tour of the `compactor` Python package
#
# A notebook in the percent format (Jupyter, VS Code and jupytext open it as cells; `python
# docs/python-tour.py` runs it top to bottom). It maps the operating modes of frame 1 over
# frequency and load as a DataFrame, draws the map in the CLI's colours, looks at one cell's
# contact force, and reconstructs the forces of a recording. It writes its pictures and the
# recording into `compactor-tour/` in the current folder. Needs the package, NumPy and pandas;
# matplotlib draws the pictures when it is installed (they are skipped otherwise).
# tests/test_tour.py in crates/compactor-py runs it.

# %%
import pathlib

import numpy as np

import compactor

try:
    import matplotlib.pyplot as plt
except ImportError:
    plt = None

OUT = pathlib.Path("compactor-tour")
OUT.mkdir(exist_ok=True)

scenario = compactor.Scenario("frame1")
print(scenario)

# %% [markdown]
# ## A mode map as a DataFrame
#
# The axes are outermost first: loads down, frequencies across. `to_dataframe()` is tidy, one
# row per cell with a MultiIndex over the axes; `period` is a nullable integer (`<NA>` where
# a cell has no period, as a chaotic one).

# %%
loads = np.arange(0.0, 751.0, 250.0)
freqs = np.arange(40.0, 60.1, 2.5)
m = compactor.classify_map(scenario, {"m_a_kg": loads, "freq_hz": freqs})
print(m)
df = m.to_dataframe()
print(df[["mode", "period", "touchdowns", "peak_force_n"]].head(10))
print(df["mode"].value_counts()[lambda n: n > 0])
peak_kn = df["peak_force_n"].unstack("freq_hz") / 1e3
print(peak_kn.round(1))

# %% [markdown]
# ## The map as a picture, in the CLI's mode colours

# %%
if plt is not None:
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    codes = df["mode"].cat.codes.to_numpy().reshape(m.shape)
    colours = ListedColormap([compactor.MODE_COLORS[mode] for mode in compactor.MODES])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.pcolormesh(freqs, loads, codes, cmap=colours, vmin=-0.5,
                  vmax=len(compactor.MODES) - 0.5, shading="nearest")
    ax.set_xlabel("exciter frequency [Hz]")
    ax.set_ylabel("static load m_a [kg]")
    seen = [mode for mode in compactor.MODES if m.counts[mode]]
    ax.legend(handles=[Patch(color=compactor.MODE_COLORS[mode], label=compactor.MODE_LABELS[mode])
                       for mode in seen], loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8)
    ax.set_title("frame1: operating modes")
    fig.tight_layout()
    fig.savefig(OUT / "modes.png", dpi=100)

# %% [markdown]
# ## One cell's contact force
#
# The cell at 50 Hz and 250 kg, simulated for 300 periods and the last 4 recorded; its mode is
# the map's.

# %%
cell = m.cell((list(loads).index(250.0), list(freqs).index(50.0)))
print(cell)
run = compactor.simulate(compactor.Scenario("frame1", {"f": 50.0, "m_a": 250.0}),
                         periods=300, record_last=4)
series = run.to_dataframe()
print(series[["contact_force_n", "exciter_force_n", "gap_m", "phase"]].describe())
if plt is not None:
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(series.index, series["contact_force_n"] / 1e3, label="contact force F_b")
    ax.plot(series.index, series["exciter_force_n"] / 1e3, label="exciter force F_ex", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [kN]")
    ax.set_title(f"50 Hz, 250 kg: {compactor.MODE_LABELS[cell.mode]}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "cell-forces.png", dpi=100)

# %% [markdown]
# ## A recording's forces
#
# No field data at hand: a synthetic recording of the same machine (a DAQ CSV export through a
# sensor model with noise, offsets and quantisation) stands in for one. `forces` reconstructs
# the exciter angle and the contact force from the accelerometers, the proximity pulses and the
# load cell; `compare` runs the model at the measured frequency and load.

# %%
rec_path, layout = compactor.synthesize_recording(
    OUT / "rec.csv", compactor.Scenario("frame1", {"m_a": 250.0}), seconds=4.0, overwrite=True)
recording = compactor.read_recording(rec_path, layout)
print(recording)
forces = compactor.forces(recording)
print(forces)
measured = forces.to_dataframe()
late = measured.loc[3.0:3.1]
print(late[["exciter_freq_hz", "contact_force_n", "load_cell_force_n"]].describe())

comparison = compactor.compare(rec_path, layout, window=(3.0, 3.3))
print(comparison)
side_by_side = comparison.to_dataframe()
if plt is not None:
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(side_by_side.index, side_by_side["measured_contact_force_n"] / 1e3, label="measured")
    ax.plot(side_by_side.index, side_by_side["simulated_contact_force_n"] / 1e3,
            label="model", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("contact force [kN]")
    ax.set_title(f"recording: {compactor.MODE_LABELS[comparison.field_mode]}, "
                 f"model: {compactor.MODE_LABELS[comparison.sim.mode]}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "recording-forces.png", dpi=100)
