"""The replay page's data: packed so that decoding gives the trace back; bad traces refused."""

from __future__ import annotations

import base64
import json
import re
import zlib
from pathlib import Path

import numpy as np
import pytest

from attentional.cli import main
from attentional.errors import InputError
from attentional.viz.palette import RGB, TOP_GOAL_RGB
from attentional.viz.replay import (
    GOAL_VALUE_KEYS,
    MOBJ_KEYS,
    PAIR_KEYS,
    STEP_KEYS,
    check_trace,
    encode_trace,
    read_trace,
    replay_html,
)
from attentional.world.objects import ObservedClass
from tests.viz.conftest import GOALS, STATIONS, SWITCH_STEP, make_need_trace, make_trace

_DTYPES = {"int8": "<i1", "int16": "<i2", "int32": "<i4", "uint16": "<u2"}


def decode(payload: dict) -> dict[str, np.ndarray]:
    """The page's decoder written again in numpy: arrays with time last."""
    buffer = zlib.decompress(base64.b64decode(payload["data"]))
    out = {}
    for header in payload["arrays"]:
        raw = np.frombuffer(
            buffer,
            _DTYPES[header["dtype"]],
            header["bytes"] // np.dtype(_DTYPES[header["dtype"]]).itemsize,
            header["offset"],
        ).reshape(header["shape"])
        if header["dtype"] == "uint16":
            values = header["low"] + raw * ((header["high"] - header["low"]) / 65535)
        elif header.get("delta"):
            first = np.array(header["first"]).reshape(raw.shape[:-1])
            values = first[..., None] + np.cumsum(raw.astype(np.int64), axis=-1)
        else:
            values = raw.astype(np.int64)
        out[header["name"]] = values
    return out


def test_decoding_gives_every_array_back(trace):
    decoded = decode(encode_trace(trace))
    np.testing.assert_array_equal(decoded["layout_cells"], trace["layout_cells"])
    for key in STEP_KEYS:
        np.testing.assert_array_equal(decoded[key], trace[key].astype(np.int64), err_msg=key)
    for key in PAIR_KEYS:
        np.testing.assert_array_equal(decoded[key], trace[key].T, err_msg=key)
    for key in MOBJ_KEYS:
        np.testing.assert_array_equal(decoded[key], np.transpose(trace[key], (1, 2, 0)))
    for key in GOAL_VALUE_KEYS:
        span = np.ptp(trace[key])
        np.testing.assert_allclose(decoded[key], trace[key].T, rtol=0, atol=span / 65535)


def test_positions_are_packed_as_single_byte_steps(trace):
    headers = {h["name"]: h for h in encode_trace(trace)["arrays"]}
    assert headers["position"]["dtype"] == "int8" and headers["position"]["delta"]
    assert headers["position"]["first"] == [1, 1]  # A (1, 1)
    assert headers["mobj_cells"]["delta"]
    # -1 where an object is not seen: jumps of more than a byte can hold are stored plainly.
    assert headers["energy"]["dtype"] == "int8" and headers["energy"]["delta"]
    assert headers["priority"]["dtype"] == "uint16"


def test_the_same_trace_gives_the_same_page(trace):
    assert replay_html(trace) == replay_html(make_trace())


def test_page_holds_its_parts_and_asks_for_nothing(trace):
    page = replay_html(trace)
    assert "/*DATA*/" not in page and "/*SCRIPT*/" not in page and "/*STYLE*/" not in page
    assert not re.search(r"https?://", page)
    assert not re.search(r"""<(script|link|img)[^>]+(src|href)=["'](?!data:)""", page)
    assert "default-src 'none'" in page
    data = re.search(r'<script id="trace-data" type="application/json">(.*?)</script>', page, re.S)
    assert data is not None
    meta = json.loads(data.group(1))["meta"]
    assert meta["goal_ids"] == [g[0] for g in GOALS]
    assert meta["motor_names"][:3] == ["STAY", "N", "NE"]


def test_the_page_colours_goals_as_the_pictures_do(trace):
    page = replay_html(trace)
    data = re.search(r'<script id="trace-data" type="application/json">(.*?)</script>', page, re.S)
    assert data is not None
    goals = json.loads(data.group(1))["meta"]["colours"]["goals"]
    # Transport, Power Monitor and Collision-Avoidance are the three top-level goals.
    transport, power, avoidance = (list(rgb) for rgb in TOP_GOAL_RGB[:3])
    assert goals == [transport] * 5 + [power] * 4 + [avoidance] * 2
    assert "<title>replay: hand10x8, 30 steps</title>" in page


def test_a_goal_name_cannot_close_the_script(trace):
    trace["goal_names"] = trace["goal_names"].astype("<U40")
    trace["goal_names"][0] = "</script><script>alert(1)</script>"
    page = replay_html(trace)
    assert "</script><script>alert(1)" not in page
    assert page.count("</script>") == 2


def test_a_light_trace_still_makes_a_page():
    trace = make_trace(detailed=False)
    page = replay_html(trace)
    assert '"has_goal_values":false' in page and '"has_mobjs":false' in page


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda t: t.pop("format"), "no 'format' array"),
        (lambda t: t.update(format=np.array(1)), "format 1; this version reads format 2"),
        (lambda t: t.pop("mobj_predicted"), "missing mobj_predicted"),
        (lambda t: t.pop("intended"), "missing intended"),
        (lambda t: t.update(energy=t["energy"][:-1]), "has shape"),
        (
            lambda t: t["position"].__setitem__((3, 0), 10),
            "position[..., 0] holds 10, outside 0 .. 9 (rows = 10)",
        ),
        (lambda t: t["motor_goal"].__setitem__(2, 11), "motor_goal holds 11, outside -1 .. "),
        (lambda t: t["goal_parents"].__setitem__(1, 4), "goal_parents must name an earlier"),
        (lambda t: t["priority"].__setitem__((0, 0), np.nan), "not finite"),
    ],
)
def test_bad_traces_are_refused_in_one_line(trace, change, message):
    change(trace)
    with pytest.raises(InputError, match=re.escape(message)) as caught:
        check_trace(trace, "t.npz")
    assert "\n" not in str(caught.value) and str(caught.value).startswith("t.npz: ")


def test_read_trace_reads_what_numpy_saved(tmp_path: Path, trace):
    path = tmp_path / "trace.npz"
    np.savez_compressed(path, **trace)
    loaded = read_trace(path)
    assert set(loaded) == set(trace)
    with pytest.raises(InputError, match="not a readable trace"):
        (tmp_path / "bad.npz").write_text("no zip")
        read_trace(tmp_path / "bad.npz")


def test_cli_writes_the_page(tmp_path: Path, trace, capsys):
    np.savez_compressed(tmp_path / "trace.npz", **trace)
    status = main(["replay", str(tmp_path / "trace.npz"), "--html", str(tmp_path / "r.html")])
    assert status == 0
    assert (tmp_path / "r.html").read_text("utf-8") == replay_html(trace)
    assert "30 steps" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], "give at least one of --html"),
        (["--html", "{dir}/r.htm"], "--html: expected a file name ending in .html"),
        (["--gif", "{dir}/r.png"], "--gif: expected a file name ending in .gif"),
        (["--gif", "{dir}/r.gif", "--start", "30"], "--start: no steps in 30..30"),
        (["--gif", "{dir}/r.gif", "--screenshot", "{dir}/r.png"], "--screenshot: takes a picture"),
        (["--html", "{dir}/r.html", "--screenshot", "{dir}/r.png", "--at", "30"], "--at: step 30"),
    ],
)
def test_cli_refuses_bad_requests_in_one_line(tmp_path: Path, trace, capsys, args, message):
    np.savez_compressed(tmp_path / "trace.npz", **trace)
    argv = [
        "replay",
        str(tmp_path / "trace.npz"),
        *(a.replace("{dir}", str(tmp_path)) for a in args),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_cli_refuses_a_missing_trace(tmp_path: Path, capsys):
    assert main(["replay", str(tmp_path / "none.npz"), "--html", str(tmp_path / "r.html")]) == 2
    assert "no such trace file" in capsys.readouterr().err
    assert not (tmp_path / "r.html").exists()


def test_motor_names_follow_the_moves_made(trace):
    from attentional.viz.replay import _motor_names

    assert _motor_names(trace)[:4] == ["STAY", "N", "NE", "E"]
    # The same path in a 4-connected world: east is action 2 (STAY, N, E, S, W).
    rook = {0: 0, 3: 2, 5: 3, 7: 4}
    steps = [0, 3, 3, 5, 7]
    # STAY, then east, east, south; the last action's move is not in the trace.
    cells = np.array([[1, 1], [1, 1], [1, 2], [1, 3], [2, 3]])
    four = {
        "action": np.array([[rook[a], 0] for a in steps]),
        "position": cells,
        "moved": np.array([0, 1, 1, 1, 1]),
        "collisions_mobj": np.zeros(5, int),
        "collisions_sobj": np.zeros(5, int),
    }
    assert _motor_names(four) == ["STAY", "N", "E", "S", "W"]
    four["action"][1, 0] = 1  # a move that fits neither table
    assert _motor_names(four) == []


def _payload(page: str) -> dict:
    data = re.search(r'<script id="trace-data" type="application/json">(.*?)</script>', page, re.S)
    assert data is not None
    return json.loads(data.group(1))


def test_the_page_has_a_bar_per_need_energy_first_with_each_level_by_step():
    trace = make_need_trace()
    payload = _payload(replay_html(trace))
    needs = payload["meta"]["needs"]
    assert [(n["name"], n["station"], n["capacity"], n["level_row"]) for n in needs] == [
        ("energy", "C", 1000, -1),
        ("water", "W", 50, 0),
        ("food", "F", 80, 1),
    ]
    assert payload["meta"]["max_energy"] == 1000 and payload["meta"]["max_energy_known"]
    levels = decode(payload)["need_levels"]  # (needs, steps), time last
    np.testing.assert_array_equal(levels, trace["need_levels"].T)
    assert levels[:, SWITCH_STEP].tolist() == [50 - SWITCH_STEP, 80 - 2 * SWITCH_STEP]


def test_a_one_need_page_has_the_energy_bar_alone_and_no_station(trace):
    payload = _payload(replay_html(trace))
    assert [n["name"] for n in payload["meta"]["needs"]] == ["energy"]
    assert not payload["meta"]["needs"][0]["capacity_known"]  # the highest in the trace
    assert "need_levels" not in {header["name"] for header in payload["arrays"]}
    shown = [kind["symbol"] for kind in payload["meta"]["kinds"] if kind["shown"]]
    assert shown == list(".#+-ABC")


def test_the_stations_are_drawn_in_their_colours_and_lettered_with_their_needs():
    payload = _payload(replay_html(make_need_trace()))
    kinds = {kind["symbol"]: kind for kind in payload["meta"]["kinds"]}
    # Coloured by the class each is seen as: CellKind 7 is W, never the MObj's class 7.
    assert kinds["W"]["code"] == 7 and kinds["W"]["rgb"] == list(RGB[ObservedClass.STATION_W])
    assert kinds["F"]["rgb"] == list(RGB[ObservedClass.STATION_F])
    assert kinds["W"]["name"] == "water's station" and kinds["F"]["name"] == "food's station"
    assert (kinds["W"]["shown"], kinds["H"]["shown"]) == (True, False)  # no H in the layout
    assert [s for s, kind in kinds.items() if kind["lettered"]] == list("ABCWFH")
    cells = decode(payload)["layout_cells"]
    assert cells[STATIONS["W"]] == 7 and cells[STATIONS["F"]] == 8
