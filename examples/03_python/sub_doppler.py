"""egoradar from Python, notebook style: a sub-Doppler scene, its range–Doppler map, a phase
estimate in NumPy in the paper authors' style beside egoradar.estimate, and that NumPy estimate
benched against the built-in methods.

    pip install ./python matplotlib
    python examples/03_python/sub_doppler.py [--out DIR] [--frames N]

Writes DIR/range_doppler.png (default DIR: egoradar-python-example/) and prints two tables.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np

import egoradar

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes" / "paper"

# %% A UGV at 15 mm/s toward three corner reflectors: a third of the Doppler bin.
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", type=Path, default=Path("egoradar-python-example"))
parser.add_argument("--frames", type=int, default=10)
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)

scene = egoradar.Scene.from_file(SCENES / "speed_ugv_0p015.toml")
sim = scene.simulate(frames=args.frames, seed=1)
cfg = sim.cfg
print(f"{scene.name}: adc {sim.adc.shape} {sim.adc.dtype}, "
      f"Doppler bin {cfg['velocity_resolution_mps'] * 1e3:.1f} mm/s, "
      f"truth {sim.truth['frame']['speed_m_s'].mean() * 1e3:.2f} mm/s")

# %% Range–Doppler map of frame 0, TX0 → RX0 (Hann windows, power in dB).
loops, chirps, rx, samples = cfg.frame_shape
x = sim.adc[0, :, 0, 0, :]                                 # [loop, sample]
# Complex baseband: every range bin is a positive range, up to cfg["max_range_m"].
rng = np.fft.fft(x * np.hanning(samples), axis=1)
rd = np.fft.fftshift(np.fft.fft(rng * np.hanning(loops)[:, None], axis=0), axes=0)
power_db = 20 * np.log10(np.abs(rd) + 1e-9)
range_m = np.arange(samples) * cfg["range_resolution_m"]
v_axis = (np.arange(loops) - loops // 2) * cfg["velocity_resolution_mps"]
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    m = ax.pcolormesh(range_m, v_axis, power_db, shading="auto", vmin=power_db.max() - 70)
    ax.set(xlabel="range (m)", ylabel="radial velocity (m/s)", ylim=(-0.5, 0.5), xlim=(0, 10),
           title=f"{Path(scene.name).stem}, frame 0, TX0→RX0")
    fig.colorbar(m, label="dB")
    fig.tight_layout()
    fig.savefig(args.out / "range_doppler.png", dpi=120)
    print(f"wrote {args.out / 'range_doppler.png'}")
except ImportError:
    print("matplotlib not installed: no plot (pip install matplotlib)")


# %% The authors' style of phase estimate, in NumPy: the strongest static range bins, each
# bin's phase unwrapped across the frame's loops (one TX, so the chirps are a loop period
# apart), a line fitted to it (radial velocity v_r = −λ/(4π)·dφ/dt, RadarTrack's phase–motion
# relation), divided by the cosine of the bin's azimuth from the RX phase progression
# (λ/2 spacing: sin θ = Δφ/π), for a platform moving along boresight; the median over bins.
def numpy_phase_speed(adc_frame: np.ndarray, cfg: egoradar.RadarConfig, bins: int = 3):
    loops, _, rx, samples = adc_frame.shape
    lam = cfg["effective_wavelength_m"]
    t = np.arange(loops) * cfg["loop_period_s"]
    r = np.fft.fft(adc_frame[:, 0, :, :] * np.hanning(samples), axis=-1)
    profile = np.abs(r).sum(axis=(0, 1))
    profile[:8] = 0                                           # the TX→RX leakage near 0 m
    peaks = [b for b in np.argsort(profile)[::-1]
             if profile[b] >= profile[b - 1] and profile[b] >= profile[min(b + 1, len(profile) - 1)]][:bins]
    speeds = []
    for b in peaks:
        phase = np.unwrap(np.angle(r[:, 0, b]))
        slope = np.polyfit(t, phase, 1)[0]
        v_r = -lam / (4 * np.pi) * slope
        dphi = np.angle(np.mean(r[:, 1:, b] * np.conj(r[:, :-1, b])))
        sin_t = np.clip(dphi / np.pi, -0.99, 0.99)
        speeds.append(v_r / np.sqrt(1 - sin_t**2))
    if not speeds:
        return None
    return {"speed_m_s": float(abs(np.median(speeds)))}


truth = sim.truth["frame"]["speed_m_s"]
ours = egoradar.estimate(sim.adc, cfg, methods=["radartrack", "doppler-interp"], imu=sim.imu)
print("\nframe  truth (mm/s)  numpy-phase  radartrack  doppler-interp")
for f in range(args.frames):
    npy = numpy_phase_speed(sim.adc[f], cfg)
    by = {e["method"]: e for e in ours if e["frame"] == f}
    cell = lambda e: f"{e['speed_m_s'] * 1e3:10.3f}" if e and e["status"] == "ok" else f"{'—':>10}"
    print(f"{f:5d}  {truth[f] * 1e3:12.3f}  "
          f"{(npy['speed_m_s'] * 1e3 if npy else float('nan')):11.3f}  "
          f"{cell(by.get('radartrack'))}  {cell(by.get('doppler-interp'))}")

# %% The NumPy estimator benched in-process beside the built-ins on the sub-Doppler speeds.
suite = args.out / "suite"
shutil.rmtree(suite, ignore_errors=True)
(suite / "paper").mkdir(parents=True)
(suite / "radar").mkdir()
shutil.copy(ROOT / "scenes" / "radar" / "iwr1843_radartrack.cfg", suite / "radar")
for name in ("speed_ugv_0p015", "speed_ugv_0p028"):
    shutil.copy(SCENES / f"{name}.toml", suite / "paper")
result = egoradar.bench(suite / "paper", methods=["radartrack", "doppler-interp", "doppler-lsq"],
                        python_estimators={"numpy-phase": numpy_phase_speed},
                        frames=args.frames, seed=1, out=args.out / "report")
print("\nmethod          MAE (mm/s)  frames with an estimate")
methods = sorted({r["method"] for r in result["rows"]})
for m in methods:
    rows = [r for r in result["rows"] if r["method"] == m]
    ok = [abs(r["speed_m_s"] - r["truth_speed_m_s"]) for r in rows if r["status"] == "ok"]
    mae = f"{np.mean(ok) * 1e3:10.3f}" if ok else f"{'—':>10}"
    print(f"{m:14s}  {mae}  {len(ok)}/{len(rows)}")
print(f"\nfull report: {args.out / 'report' / 'report.md'}")
