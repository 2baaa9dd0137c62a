#!/usr/bin/env python3
"""Writes tests/bad_inputs/: the bad-input corpus replayed by tests/e2e/bad_inputs.rs.

Each case is a file (or a few) and a [[case]] entry of manifest.toml: the egoradar arguments
(run in a fresh copy of this folder), the expected exit code and substrings of the one stderr
line (`stderr` — the file and location, then the field or message). Run from the repo root:
`python3 tests/bad_inputs/make_corpus.py` (it rewrites the folder; the files are committed).
"""
import os, sys, shutil, struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)))
PAPER = open(os.path.join(ROOT, "..", "..", "scenes", "radar", "iwr1843_radartrack.cfg")).read()

cases = []

def w(rel, data):
    p = os.path.join(ROOT, rel)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(p, mode) as f:
        f.write(data)

def case(name, args, stderr, exit=2, note=""):
    cases.append((name, args, exit, stderr, note))

def line_of(text, prefix):
    for i, l in enumerate(text.split("\n")):
        if l.startswith(prefix):
            return i + 1
    raise KeyError(prefix)

# ---------------------------------------------------------------- cfg (`config show`)
def cfg_case(name, text, stderr, note=""):
    rel = f"cfg/{name}.cfg"
    w(rel, text)
    case(f"cfg_{name}", ["config", "show", rel], [rel] + stderr, note=note)

P = PAPER
L = lambda prefix: line_of(P, prefix)
cfg_case("tab", P.replace("channelCfg 15 7 0", "channelCfg 15\t7 0"), [f":{L('channelCfg')}:", "tab at column"])
cfg_case("bad_number", P.replace("profileCfg 0 77 19", "profileCfg 0 7x7 19"), [f":{L('profileCfg')}:", "profileCfg.startFreq", "7x7"])
cfg_case("missing_arg", P.replace("adcCfg 2 1", "adcCfg 2"), [f":{L('adcCfg')}:", "adcCfg.adcOutputFmt"])
cfg_case("extra_arg", P.replace("adcCfg 2 1", "adcCfg 2 1 7"), [f":{L('adcCfg')}:", "first extra: '7'"])
cfg_case("period_short", P.replace("frameCfg 0 2 182 0 100 1 0", "frameCfg 0 2 182 0 30 1 0"), [f":{L('frameCfg')}:", "framePeriodicity"])
cfg_case("line_257", P.replace("sensorStop", "% " + "x" * 300 + "\nsensorStop"), [f":{L('sensorStop')}:", "at most 256"])
cfg_case("tokens_41", P.replace("sensorStop", "sensorStop" + " 1" * 41), [f":{L('sensorStop')}:", "at most 40"])
cfg_case("dup_channel", P.replace("channelCfg 15 7 0", "channelCfg 15 7 0\nchannelCfg 15 7 0"), [f":{L('channelCfg') + 1}:", "given twice"])
cfg_case("no_frame", P.replace("frameCfg 0 2 182 0 100 1 0\n", ""), ["frameCfg", "missing"])
cfg_case("no_profile", P.replace("profileCfg 0 77 19 6 53 0 0 75 1 256 5500 0 0 30\n", ""), ["profileCfg", "missing"])
cfg_case("undefined_profile", P.replace("chirpCfg 1 1 0 0", "chirpCfg 1 1 3 0"), [f":{L('chirpCfg 1')}:", "profileId"])
cfg_case("tx_not_enabled", P.replace("channelCfg 15 7 0", "channelCfg 15 5 0"), ["chirpCfg.txEnable"])
cfg_case("bom_channel", "\ufeff" + "\n".join(l for l in P.split("\n") if not l.startswith("%")).replace("sensorStop\nflushCfg\ndfeDataOutputMode 1\n", ""), [":1:", "channelCfg", "byte-order mark"])
cfg_case("nan_slope", P.replace("0 0 75 1 256", "0 0 nan 1 256"), [f":{L('profileCfg')}:", "freqSlopeConst", "nan"])
cfg_case("inf_start", P.replace("profileCfg 0 77 19", "profileCfg 0 inf 19"), [f":{L('profileCfg')}:", "startFreq"])
cfg_case("huge_start", P.replace("profileCfg 0 77 19", "profileCfg 0 1e308 19"), [f":{L('profileCfg')}:", "startFreq"])
cfg_case("zero_slope", P.replace("0 0 75 1 256", "0 0 0 1 256"), [f":{L('profileCfg')}:", "freqSlopeConst"])
cfg_case("zero_samples", P.replace("75 1 256 5500", "75 1 0 5500"), [f":{L('profileCfg')}:", "numAdcSamples"])
cfg_case("zero_rate", P.replace("256 5500 0 0 30", "256 0 0 0 30"), [f":{L('profileCfg')}:", "digOutSampleRate"])
cfg_case("zero_loops", P.replace("frameCfg 0 2 182", "frameCfg 0 2 0"), [f":{L('frameCfg')}:", "numLoops"])
cfg_case("rx_none", P.replace("channelCfg 15 7 0", "channelCfg 0 7 0"), [f":{L('channelCfg')}:", "rxChannelEn"])
cfg_case("chirp_twice", P.replace("chirpCfg 1 1 0", "chirpCfg 0 1 0"), ["chirpCfg", "chirp index"])
cfg_case("negative_idle", P.replace("profileCfg 0 77 19", "profileCfg 0 77 -19"), [f":{L('profileCfg')}:", "idleTime"])
cfg_case("empty", "", ["missing required command"])
cfg_case("cr_only", P.replace("\n", "\r"), [":1:", "at most 256"])
cfg_case("nul_byte", P.replace("adcCfg 2 1", "adcCfg 2\x001"), [f":{L('adcCfg')}:", "adcCfg"])
# Not packable in DCA1000 lane pairs: 181 loops x 3 chirps x 3 RX x 255 samples is odd.
cfg_case("odd_pack", P.replace("channelCfg 15 7 0", "channelCfg 7 7 0").replace("75 1 256 5500", "75 1 255 5500").replace("frameCfg 0 2 182 0 100", "frameCfg 0 2 181 0 100"), [f":{L('profileCfg')}:", "numAdcSamples", "lane pairs"])
# 512 chirps x 255 loops x 4 RX x 512 samples x 4 B = 1.07 GB per frame.
big = P.replace("chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 4\nchirpCfg 2 2 0 0 0 0 0 2", "chirpCfg 0 511 0 0 0 0 0 1").replace("frameCfg 0 2 182 0 100 1 0", "frameCfg 0 511 255 0 1000 1 0").replace("75 1 256 5500", "30 1 512 5500").replace("profileCfg 0 77 19 6 53", "profileCfg 0 77 3 6 100").replace("channelCfg 15 7 0", "channelCfg 15 1 0")
cfg_case("frame_too_big", big, [f":{line_of(big, 'frameCfg')}:", "frameCfg", "--max-frame-bytes"])
cfg_case("nonutf8", P.replace("adcCfg 2 1", "adcCfg 2 1 QQ").encode().replace(b"QQ", b"\xff\xfe"), ["byte offset", f":{L('adcCfg')}:"])
cfg_case("long_token", P.replace("sensorStop", "y" * 300), [f":{L('sensorStop')}:", "at most 256", "y" * 80 + "…"])
os.makedirs(os.path.join(ROOT, "cfg", "a_directory.cfg"), exist_ok=True)
w("cfg/a_directory.cfg/.keep", "")
case("cfg_is_directory", ["config", "show", "cfg/a_directory.cfg"], ["cfg/a_directory.cfg", "cannot read"])
case("cfg_absent", ["config", "show", "cfg/absent.cfg"], ["cfg/absent.cfg", "cannot read"])
case("cfg_huge_line", ["config", "show", "{GEN:huge_line.cfg}"], ["huge_line.cfg", "bytes"], note="generated: a 100 MB cfg line without a newline")

# ---------------------------------------------------------------- scenes (`scene check`, `simulate`, …)
w("radar/paper.cfg", PAPER)
HEAD = 'radar_cfg = "../radar/paper.cfg"\nduration_s = 1.0\nseed = 1\n'
PLAT = '[platform]\nkind = "ugv"\nheading_deg = 90.0\nspeed_m_s = 0.3\n'
CORNER = '[[reflectors]]\nkind = "corner"\nposition_m = [0.0, 3.0, 0.3]\nrcs_dbsm = 5.0\n'
GOOD = HEAD + PLAT + CORNER

def scene_case(name, text, stderr, cmd=("scene", "check"), extra=(), note=""):
    rel = f"scene/{name}.toml"
    w(rel, text)
    args = list(cmd) + [rel] + list(extra)
    case(f"scene_{name}", args, [rel] + stderr, note=note)

def lc(text, needle):
    i = text.index(needle)
    return f":{text[:i].count(chr(10)) + 1}:"

t = GOOD.replace("duration_s = 1.0", "duration_s = 1.0 ]")
scene_case("syntax", t, [":2:"])
t = GOOD + "colour = \"red\"\n"
scene_case("unknown_key", GOOD.replace("seed = 1\n", "seed = 1\ncolour = \"red\"\n"), [":4:", "colour"])
t = GOOD.replace("duration_s = 1.0", 'duration_s = "one"')
scene_case("wrong_type", t, [":2:", "duration_s"])
scene_case("no_duration", GOOD.replace("duration_s = 1.0\n", ""), ["duration_s"])
t = GOOD.replace("duration_s = 1.0", "duration_s = nan")
scene_case("nan_duration", t, [":2:", "duration_s", "finite"])
t = GOOD.replace("duration_s = 1.0", "duration_s = -1.0")
scene_case("negative_duration", t, [":2:", "duration_s"])
t = GOOD.replace("duration_s = 1.0", "duration_s = 601.0")
scene_case("long_duration", t, [":2:", "duration_s", "600"])
t = GOOD.replace("duration_s = 1.0", "duration_s = 0.01")
scene_case("zero_frames", t, [":2:", "duration_s", "0 frames"])
t = GOOD.replace("speed_m_s = 0.3", "speed_m_s = 5.0")
scene_case("platform_past_vmax", t, [lc(t, "speed_m_s = 5.0"), "platform.speed_m_s", "max velocity"])
HEADON = HEAD.replace("duration_s = 1.0", "duration_s = 0.5") + PLAT.replace("speed_m_s = 0.3", "speed_m_s = 3.0") + CORNER.replace("[0.0, 3.0, 0.3]", "[1.0, 6.0, 0.3]") + \
    '[[movers]]\nkind = "car"\nwaypoints_m = [[0.0, 8.0], [0.0, -8.0]]\nspeed_m_s = 3.0\n'
def lc_last(text, needle):
    i = text.rindex(needle)
    return f":{text[:i].count(chr(10)) + 1}:"
scene_case("headon_past_vmax", HEADON, [lc_last(HEADON, "speed_m_s = 3.0"), "movers[0].speed_m_s", "max velocity"])
t = GOOD.replace("speed_m_s = 0.3", "speed_profile = [[0.0, 0.1], [0.0, 0.2]]")
scene_case("profile_not_increasing", t, [lc(t, "speed_profile"), "speed_profile[1][0]"])
FLOOR100K = GOOD + '[[reflectors]]\nkind = "floor"\nposition_m = [0.0, 0.0, 0.0]\nsize_m = [100000.0, 100000.0]\nscatterer_spacing_m = 0.05\n'
scene_case("floor_100km", FLOOR100K, [lc(FLOOR100K, "scatterer_spacing_m"), "reflectors[1].scatterer_spacing_m", "--max-scatterers", "memory"])
WALL100K = GOOD + '[[reflectors]]\nkind = "wall"\nstart_m = [-50000.0, 5.0]\nend_m = [50000.0, 5.0]\nheight_m = 2.5\nscatterer_spacing_m = 0.05\n'
scene_case("wall_100km", WALL100K, [lc(WALL100K, "scatterer_spacing_m"), "reflectors[1].scatterer_spacing_m", "--max-scatterers"])
FOUR = GOOD + CORNER.replace("[0.0, 3.0", "[1.0, 3.0") + CORNER.replace("[0.0, 3.0", "[2.0, 3.0") + CORNER.replace("[0.0, 3.0", "[3.0, 3.0")
scene_case("more_than_max_scatterers", FOUR, ["reflectors", "--max-scatterers", "limit of 3"], extra=("--max-scatterers", "3"))
t = GOOD.replace("rcs_dbsm = 5.0", "rcs_dbsm = 1e308")
scene_case("rcs_1e308", t, [lc(t, "rcs_dbsm"), "reflectors[0].rcs_dbsm"])
t = GOOD.replace("rcs_dbsm = 5.0", "rcs_m2 = -1.0")
scene_case("rcs_negative", t, [lc(t, "rcs_m2"), "reflectors[0].rcs_m2"])
t = GOOD.replace('kind = "corner"', 'kind = "corner" # caf\xe9').encode("latin-1")
scene_case("nonutf8", t, ["byte offset", ":9:", "0xE9"])
t = GOOD.replace("../radar/paper.cfg", "../radar/absent.cfg")
scene_case("cfg_absent", t, [":1:", "radar_cfg", "absent.cfg"])
t = GOOD.replace("../radar/paper.cfg", "../cfg/tab.cfg")
scene_case("cfg_bad", t, [":1:", "radar_cfg", "tab"])
UAV = HEAD + '[platform]\nkind = "uav"\nstart_m = [0.0, 0.0, 1.0]\nheading_deg = 90.0\nspeed_m_s = 0.2\n' + CORNER
t = UAV.replace("seed = 1\n", "seed = 1\nphysics_dt_s = 1e-9\n")
scene_case("physics_steps", t, [lc(t, "physics_dt_s"), "physics_dt_s", "--max-physics-steps"])
t = UAV.replace("seed = 1\n", "seed = 1\nphysics_dt_s = 0.1\n")
scene_case("physics_dt_big", t, [lc(t, "physics_dt_s"), "physics_dt_s"])
t = UAV.replace("[0.0, 0.0, 1.0]", "[0.0, 0.0, 0.1]")
scene_case("uav_on_ground", t, [lc(t, "start_m"), "platform.start_m"])
t = GOOD + '[[movers]]\nkind = "person"\nwaypoints_m = [[0.0, 8.0]]\nspeed_m_s = 1.0\n'
scene_case("mover_one_waypoint", t, [lc(t, "waypoints_m"), "movers[0].waypoints_m"])
t = GOOD + '[[movers]]\nkind = "person"\nwaypoints_m = [[0.0, 8.0], [0.0, 8.0]]\nspeed_m_s = 1.0\n'
scene_case("mover_repeated_waypoint", t, ["movers[0].waypoints_m[1]"])
t = GOOD + '[[reflectors]]\nkind = "wall"\nstart_m = [0.0, 5.0]\nend_m = [0.01, 5.0]\n'
scene_case("wall_too_short", t, ["reflectors[1].end_m"])
t = GOOD + '[[reflectors]]\nkind = "wall"\nstart_m = [0.0, 5.0]\nend_m = [3.0, 5.0]\nedge_m = 0.1\n'
scene_case("key_of_other_kind", t, [lc(t, "edge_m"), "reflectors[1].edge_m", "not a key"])
t = GOOD.replace("rcs_dbsm = 5.0", "rcs_dbsm = 5.0\nrcs_m2 = 1.0")
scene_case("rcs_both", t, ["reflectors[0].rcs_m2", "not both"])
t = GOOD + "[multipath]\nmax_bounces = 3\n"
scene_case("bounces_3", t, [lc(t, "max_bounces"), "multipath.max_bounces"])
t = GOOD + "[imu]\nrate_hz = 1e6\n"
scene_case("imu_rate", t, [lc(t, "rate_hz"), "imu.rate_hz"])
t = GOOD.replace("[0.0, 3.0, 0.3]", "[0.0, 1e300, 0.3]")
scene_case("position_1e300", t, [lc(t, "position_m"), "reflectors[0].position_m"])
t = GOOD.replace("speed_m_s = 0.3", "speed_m_s = inf")
scene_case("inf_speed", t, [lc(t, "speed_m_s"), "platform.speed_m_s", "finite"])
t = GOOD + '[[reflectors]]\nkind = "floor"\nposition_m = [0.0, 0.0, 0.0]\nsize_m = [4.0, 4.0]\nscatterer_spacing_m = -0.5\n'
scene_case("spacing_negative", t, [lc(t, "scatterer_spacing_m"), "reflectors[1].scatterer_spacing_m"])
t = GOOD + '[[reflectors]]\nkind = "floor"\nposition_m = [0.0, 0.0, 0.0]\nsize_m = [4.0, 4.0]\nscatterer_spacing_m = 0.01\n'
scene_case("spacing_small", t, [lc(t, "scatterer_spacing_m"), "reflectors[1].scatterer_spacing_m"])
t = GOOD + '[[reflectors]]\nkind = "floor"\nposition_m = [0.0, 0.0, 0.0]\nsize_m = [4.0, 4.0, 1.0]\n'
scene_case("floor_size_3", t, [lc(t, "size_m"), "reflectors[1].size_m"])
t = HEAD + '[platform]\nkind = "handheld"\nheading_deg = 90.0\nspeed_m_s = 0.3\n[platform.handheld]\nswing_deg = 90.0\n' + CORNER
scene_case("handheld_swing", t, [lc(t, "swing_deg"), "platform.handheld.swing_deg"])
scene_case("empty", "", ["missing"])
scene_case("many_frames", GOOD, [":2:", "duration_s", "--max-scene-frames"], extra=("--max-scene-frames", "3"))
FLOORGRID = GOOD + '[[reflectors]]\nkind = "floor"\nposition_m = [0.0, 0.0, 0.0]\nsize_m = [4.0, 4.0]\nscatterer_spacing_m = 0.5\n[multipath]\nmax_bounces = 2\n'
scene_case("paths_per_chirp", FLOORGRID, [lc(FLOORGRID, "max_bounces"), "multipath.max_bounces", "--max-paths-per-chirp"], extra=("--max-paths-per-chirp", "10"))
os.makedirs(os.path.join(ROOT, "scene", "a_directory.toml"), exist_ok=True)
w("scene/a_directory.toml/.keep", "")
case("scene_is_directory", ["scene", "check", "scene/a_directory.toml"], ["scene/a_directory.toml", "cannot read"])
case("scene_absent", ["scene", "check", "scene/absent.toml"], ["scene/absent.toml", "cannot read"])

# The same validation in every command that takes a scene (nothing written: `out` stays absent).
case("simulate_past_vmax", ["simulate", "scene/platform_past_vmax.toml", "--out", "out"], ["scene/platform_past_vmax.toml", "platform.speed_m_s", "max velocity"])
case("simulate_headon_past_vmax", ["simulate", "scene/headon_past_vmax.toml", "--out", "out"], ["scene/headon_past_vmax.toml", "movers[0].speed_m_s", "max velocity"])
case("simulate_zero_frames", ["simulate", "scene/zero_frames.toml", "--out", "out"], ["scene/zero_frames.toml", "0 frames"])
case("simulate_floor_100km", ["simulate", "scene/floor_100km.toml", "--out", "out"], ["scene/floor_100km.toml", "--max-scatterers"])
case("simulate_frames_0", ["simulate", "scene/good.toml", "--out", "out", "--frames", "0"], ["--frames", "at least 1"])
case("simulate_frames_beyond", ["simulate", "scene/good.toml", "--out", "out", "--frames", "100000"], ["--frames", "scene/good.toml"])
w("scene/good.toml", GOOD)
t = GOOD + "[signal]\nadc = false\n"
w("scene/adc_off.toml", t)
case("simulate_adc_off", ["simulate", "scene/adc_off.toml", "--out", "out"], ["scene/adc_off.toml", "adc = false"])
os.makedirs(os.path.join(ROOT, "suite_vmax"), exist_ok=True)
w("suite_vmax/a_good.toml", GOOD.replace("../radar/paper.cfg", "../radar/paper.cfg"))
w("suite_vmax/b_headon.toml", HEADON)
case("bench_headon_past_vmax", ["bench", "suite_vmax", "--out", "out", "--frames", "1"], ["suite_vmax/b_headon.toml", "movers[0].speed_m_s", "max velocity"])
os.makedirs(os.path.join(ROOT, "suite_zero"), exist_ok=True)
w("suite_zero/zero.toml", GOOD.replace("duration_s = 1.0", "duration_s = 0.01"))
case("bench_zero_frames", ["bench", "suite_zero", "--out", "out"], ["suite_zero/zero.toml", "0 frames"])
case("sweep_headon_past_vmax", ["sweep", "scene/headon_past_vmax.toml", "--speed", "0.1,0.2", "--out", "out"], ["scene/headon_past_vmax.toml", "movers[0].speed_m_s", "max velocity"])
case("view_headon_past_vmax", ["view", "scene/headon_past_vmax.toml", "--out", "out.rrd"], ["scene/headon_past_vmax.toml", "movers[0].speed_m_s", "max velocity"])
case("view_zero_frames", ["view", "scene/zero_frames.toml", "--out", "out.rrd"], ["scene/zero_frames.toml", "0 frames"])
# Found by a fuzzing helper session (stop 17).
t = GOOD.replace("speed_m_s = 0.3", "speed_profile = [[0.0, 0.1, 7.0]]")
scene_case("knot_three_numbers", t, [lc(t, "speed_profile"), "platform.speed_profile", "element [0]", "exactly 2 numbers"])
MOVER3 = GOOD + '[[movers]]\nkind = "car"\nwaypoints_m = [[0.0, 3.0, 5.0], [1.0, 3.0, 7.0]]\nspeed_m_s = 0.3\n'
scene_case("waypoint_three_numbers", MOVER3, [lc(MOVER3, "waypoints_m"), "movers[0].waypoints_m", "element [0]", "exactly 2 numbers"])
t = GOOD.replace("seed = 1\n", "seed = 1\nseed = 2\n")
scene_case("duplicate_key", t, [":4:", "seed", "duplicate key"])
PERSON_FAST = GOOD + '[[movers]]\nkind = "person"\nwaypoints_m = [[0.0, 3.0], [1.0, 3.0]]\nspeed_m_s = 0.3\ngait_hz = 1e9\n'
scene_case("gait_1e9", PERSON_FAST, [lc(PERSON_FAST, "gait_hz"), "movers[0].gait_hz", "[0, 5]"])
t = GOOD.replace(PLAT, PLAT + "[platform.ugv]\nsuspension_mm = 1e6\n")
scene_case("suspension_huge", t, [lc(t, "suspension_mm"), "platform.ugv.suspension_mm", "[0, 50]"])
UAV_FAST = HEAD + '[platform]\nkind = "uav"\nstart_m = [0.0, 0.0, 1.0]\nheading_deg = 90.0\nspeed_m_s = 0.2\n[platform.uav]\nvibration_um = 1000.0\nvibration_hz = 2000.0\n' + CORNER
scene_case("uav_vibration_past_vmax", UAV_FAST, [lc(UAV_FAST, "vibration_um"), "platform.uav.vibration_um", "2π·f·A"])
t = GOOD + "[signal]\ntx_power_dbm = 1e5\n"
scene_case("tx_power_1e5", t, [lc(t, "tx_power_dbm"), "signal.tx_power_dbm", "1e5"])
t = GOOD + "[signal]\nadc_full_scale_dbm = -1e300\n"
w("scene/full_scale_tiny.toml", t)
case("simulate_full_scale_tiny", ["simulate", "scene/full_scale_tiny.toml", "--out", "out"], ["scene/full_scale_tiny.toml", "signal.adc_full_scale_dbm"])
w("radar/rx_gain_3000.cfg", PAPER.replace(" 0 0 30\n", " 0 0 3000\n"))
t = GOOD.replace("../radar/paper.cfg", "../radar/rx_gain_3000.cfg")
scene_case("cfg_rx_gain_3000", t, [":1:", "radar_cfg", "rx_gain_3000.cfg", "rxGain 3000"])
case("simulate_rerun_cfg_rx_gain_3000", ["simulate", "scene/cfg_rx_gain_3000.toml", "--out", "out", "--rerun", "out.rrd"], ["scene/cfg_rx_gain_3000.toml", "rxGain"])
case("sweep_point_past_vmax", ["sweep", "scene/good.toml", "--speed", "0.1,5.0", "--frames", "1", "--out", "out"], ["scene/good.toml", "sweep point speed_m_s=5", "max velocity"])
case("sweep_too_many_points", ["sweep", "scene/good.toml", "--speed", "0.1:0.2:lin100000000", "--out", "out"], ["--speed", "at most 10000"])
case("cli_jobs_10000", ["bench", "suite_zero", "--jobs", "10000", "--out", "out"], ["--jobs", "10000"])
w("not_a_dir", "a file\n")
os.makedirs(os.path.join(ROOT, "suite_good"), exist_ok=True)
w("suite_good/good.toml", GOOD)
case("bench_rerun_under_a_file", ["bench", "suite_good", "--frames", "1", "--rerun", "not_a_dir/r", "--out", "out"], ["--rerun", "not_a_dir/r"])

# ---------------------------------------------------------------- .bin (`estimate`)
TINY = """sensorStop
flushCfg
dfeDataOutputMode 1
channelCfg 1 1 0
adcCfg 2 1
adcbufCfg -1 0 1 1 1
profileCfg 0 77 19 6 53 0 0 75 1 16 5500 0 0 30
chirpCfg 0 0 0 0 0 0 0 1
frameCfg 0 0 16 2 100 1 0
sensorStart
"""
w("bin/tiny.cfg", TINY)
TINY12 = TINY.replace("adcCfg 2 1", "adcCfg 0 1")
w("bin/tiny12.cfg", TINY12)
FRAME = 16 * 16 * 4
w("bin/empty.bin", b"")
case("bin_empty", ["estimate", "--bin", "bin/empty.bin", "--cfg", "bin/tiny.cfg"], ["bin/empty.bin", "byte offset 0", "no frame"])
w("bin/truncated.bin", bytes(FRAME + 100))
case("bin_truncated", ["estimate", "--strict", "--bin", "bin/truncated.bin", "--cfg", "bin/tiny.cfg"], ["bin/truncated.bin", f"byte offset {FRAME}"])
w("bin/three_frames.bin", bytes(3 * FRAME))
case("bin_too_many_frames", ["estimate", "--bin", "bin/three_frames.bin", "--cfg", "bin/tiny.cfg"], ["bin/three_frames.bin", f"byte offset {2 * FRAME}", "numFrames"])
w("bin/out_of_range.bin", bytes(40) + struct.pack("<h", 0x7fff) + bytes(FRAME - 42))
case("bin_word_out_of_range", ["estimate", "--bin", "bin/out_of_range.bin", "--cfg", "bin/tiny12.cfg"], ["bin/out_of_range.bin", "byte offset 40", "12-bit"])
w("bin/half_frame.bin", bytes(FRAME // 2))
case("bin_half_frame", ["estimate", "--bin", "bin/half_frame.bin", "--cfg", "bin/tiny.cfg"], ["bin/half_frame.bin", "byte offset 0"])
os.makedirs(os.path.join(ROOT, "bin", "a_directory.bin"), exist_ok=True)
w("bin/a_directory.bin/.keep", "")
case("bin_is_directory", ["estimate", "--bin", "bin/a_directory.bin", "--cfg", "bin/tiny.cfg"], ["bin/a_directory.bin"])
case("bin_absent", ["estimate", "--bin", "bin/absent.bin", "--cfg", "bin/tiny.cfg"], ["bin/absent.bin", "byte offset 0"])
case("bin_cfg_bad", ["estimate", "--bin", "bin/empty.bin", "--cfg", "cfg/tab.cfg"], ["cfg/tab.cfg", "tab at column"])
case("bin_cfg_unpackable", ["estimate", "--bin", "bin/empty.bin", "--cfg", "cfg/odd_pack.cfg"], ["cfg/odd_pack.cfg", "numAdcSamples"])
def capture(name, files):
    for f, data in files.items():
        w(f"capture_{name}/{f}", data)
capture("no_cfg", {"adc_data.bin": bytes(FRAME)})
case("capture_no_cfg", ["estimate", "capture_no_cfg"], ["capture_no_cfg/radar.cfg", "cannot read"])
capture("bad_imu", {"adc_data.bin": bytes(FRAME), "radar.cfg": TINY, "imu.csv": "t_s,ax\n1,2\n"})
case("capture_bad_imu", ["estimate", "capture_bad_imu"], ["capture_bad_imu/imu.csv", "line 1"])
capture("bad_truth_header", {"adc_data.bin": bytes(FRAME), "radar.cfg": TINY, "truth.csv": "frame,speed\n0,1\n"})
case("capture_bad_truth_header", ["estimate", "capture_bad_truth_header"], ["capture_bad_truth_header/truth.csv", "line 1", "header"])
capture("nan_truth", {"adc_data.bin": bytes(FRAME), "radar.cfg": TINY, "truth.csv": "frame,t_s,t_first_chirp_s,t_last_chirp_s,chirps,speed_m_s,vx_m_s,vy_m_s,vz_m_s,heading_rad,vx_world_m_s,vy_world_m_s,vz_world_m_s,wx_rad_s,wy_rad_s,wz_rad_s,inst_speed_m_s,inst_vx_m_s,inst_vy_m_s,inst_vz_m_s,inst_heading_rad\n0,0.0,0.0,0.0,1,nan,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n"})
case("capture_nan_truth", ["estimate", "capture_nan_truth"], ["capture_nan_truth/truth.csv", "line 2", "speed_m_s"])
capture("empty_bin", {"adc_data.bin": b"", "radar.cfg": TINY})
case("capture_empty_bin", ["estimate", "capture_empty_bin"], ["capture_empty_bin/adc_data.bin", "no frame"])
capture("empty_imu", {"adc_data.bin": bytes(FRAME), "radar.cfg": TINY, "imu.csv": ""})
case("capture_empty_imu", ["estimate", "capture_empty_imu"], ["capture_empty_imu/imu.csv", "line 1", "empty file"])
case("estimate_out_partial", ["estimate", "--strict", "--bin", "bin/truncated.bin", "--cfg", "bin/tiny.cfg", "--out", "est.csv"], ["bin/truncated.bin"])

# ---------------------------------------------------------------- CLI arguments
case("cli_unknown_subcommand", ["frobnicate"], ["frobnicate"])
case("cli_unknown_flag", ["scene", "check", "scene/good.toml", "--colour"], ["--colour"])
case("cli_frames_not_number", ["simulate", "scene/good.toml", "--out", "out", "--frames", "abc"], ["--frames", "abc"])
case("cli_simulate_no_out", ["simulate", "scene/good.toml"], ["--out"])
case("cli_max_scatterers_negative", ["scene", "check", "scene/good.toml", "--max-scatterers", "-1"], ["'-1'"])
case("cli_config_show_no_file", ["config", "show"], ["FILE"])
case("cli_merge_no_dirs", ["bench", "merge"], ["DIRS"])
case("cli_bad_cfar", ["estimate", "capture_no_cfg", "--cfar", "xx"], ["--cfar", "xx"])
case("cli_sweep_no_param", ["sweep", "scene/good.toml", "--out", "out"], ["--speed"])
case("cli_sweep_bad_range", ["sweep", "scene/good.toml", "--speed", "1:2:foo", "--out", "out"], ["--speed", "foo"])
case("cli_view_not_rrd", ["view", "scene/good.toml", "--out", "x.txt"], ["--out", "x.txt", ".rrd"])
case("cli_methods_unknown", ["bench", "suite_zero", "--methods", "nope", "--out", "out"], ["--methods", "nope"])
case("cli_shard_bad", ["bench", "suite_zero", "--shard", "3/2", "--out", "out"], ["--shard", "3/2"])
case("cli_external_no_command", ["bench", "suite_zero", "--external", "noequals", "--out", "out"], ["--external", "noequals"])
case("cli_estimate_nothing", ["estimate"], ["DIR", "--bin"])
case("cli_long_token", ["scene", "check", "scene/good.toml", "--" + "z" * 300], ["--zzzz"])

def toml_str(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'

with open(os.path.join(ROOT, "manifest.toml"), "w") as f:
    f.write("# The bad-input corpus: written by make_corpus.py (edit that, then rerun it).\n")
    f.write("# Each case runs `egoradar ARGS` in a fresh copy of this folder under a 1 GiB\n")
    f.write("# address-space limit and must exit with `exit`, print exactly one stderr line holding\n")
    f.write("# every `stderr` substring, never panic, and leave the folder as it was.\n")
    f.write("# `{GEN:NAME}` in an argument is a file the test generates (too big to commit).\n\n")
    for name, args, code, stderr, note in cases:
        f.write("[[case]]\n")
        f.write(f"name = {toml_str(name)}\n")
        if note:
            f.write(f"note = {toml_str(note)}\n")
        f.write("args = [" + ", ".join(toml_str(a) for a in args) + "]\n")
        f.write(f"exit = {code}\n")
        f.write("stderr = [" + ", ".join(toml_str(s) for s in stderr) + "]\n\n")
print(f"{len(cases)} cases")
