"""GIF and MP4 of a trace: the frames asked for, the robot where the trace says."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import numpy as np
import pytest
from matplotlib.animation import PillowWriter
from PIL import Image

from attentional.cli import main
from attentional.errors import InputError
from attentional.viz import animation
from attentional.viz.animation import FrameRenderer, default_stride, frame_steps, write_animation
from attentional.viz.palette import AGENT_RGB, ITEM_RGB, RGB
from attentional.world.objects import ObservedClass
from tests.viz.conftest import COLLISION_STEP, STEPS, make_trace


def test_default_stride_keeps_frames_under_the_limit():
    assert default_stride(300) == 1
    assert default_stride(301) == 2
    assert default_stride(5000) == 17  # 295 frames
    assert len(frame_steps(5000, default_stride(5000))) <= 300


def test_frame_steps_and_their_range():
    assert frame_steps(30, 10).tolist() == [0, 10, 20]
    assert frame_steps(30, 4, start=5, stop=17).tolist() == [5, 9, 13]
    assert frame_steps(30, 1, start=28, stop=99).tolist() == [28, 29]
    with pytest.raises(InputError, match="no steps"):
        frame_steps(30, 1, start=30)


def test_renderer_draws_the_robot_and_objects_where_the_trace_says(trace):
    px = 10
    image = FrameRenderer(trace, px).render(COLLISION_STEP)
    row, col = trace["position"][COLLISION_STEP]
    assert tuple(image[row * px + 5, col * px + 2]) == AGENT_RGB
    for r, c in trace["mobj_cells"][COLLISION_STEP]:
        assert tuple(image[r * px + 5, c * px + 5]) == RGB[ObservedClass.MOBJ]
    # The predicted cell of object 7 is outlined; object 9 is not seen.
    r, c = trace["mobj_predicted"][COLLISION_STEP, 0]
    assert tuple(image[r * px, c * px + 5]) == RGB[ObservedClass.MOBJ]
    carrying = FrameRenderer(trace, px).render(3)
    row, col = trace["position"][3]
    assert tuple(carrying[row * px + 5, col * px + 5]) == ITEM_RGB


def test_gif_has_the_frames_asked_for(tmp_path: Path, trace):
    path = tmp_path / "run.gif"
    frames = write_animation(trace, path, stride=10, fps=5)
    assert frames == 3
    with Image.open(path) as gif:
        assert gif.format == "GIF"
        assert gif.n_frames == 3
        assert gif.info["duration"] == 200


def test_cli_writes_a_gif(tmp_path: Path, trace, capsys):
    np.savez_compressed(tmp_path / "trace.npz", **trace)
    argv = ["replay", str(tmp_path / "trace.npz"), "--gif", str(tmp_path / "r.gif")]
    assert main([*argv, "--start", "20", "--stride", "5"]) == 0
    assert "2 frames" in capsys.readouterr().out
    with Image.open(tmp_path / "r.gif") as gif:
        assert gif.n_frames == 2


def test_mp4_without_ffmpeg_is_one_line_and_status_2(tmp_path: Path, trace, capsys, monkeypatch):
    monkeypatch.setattr(animation, "can_write_mp4", lambda: False)
    np.savez_compressed(tmp_path / "trace.npz", **trace)
    status = main(["replay", str(tmp_path / "trace.npz"), "--mp4", str(tmp_path / "r.mp4")])
    assert status == 2
    err = capsys.readouterr().err
    assert err == "--mp4: needs ffmpeg, which is not installed here (use --gif)\n"
    assert not (tmp_path / "r.mp4").exists()


@pytest.mark.skipif(not animation.can_write_mp4(), reason="ffmpeg is not installed")
def test_mp4_where_ffmpeg_exists(tmp_path: Path, trace):
    path = tmp_path / "run.mp4"
    assert write_animation(trace, path, stride=STEPS // 3) == 3
    assert path.read_bytes()[4:8] == b"ftyp"


@pytest.mark.parametrize("frames_before", [0, 2])
@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_while_writing_a_gif_leaves_no_file(
    frames_before, stop, tmp_path: Path, trace, capsys, monkeypatch
):
    grab = PillowWriter.grab_frame
    grabbed = []

    def signalled_grab(writer, **kwargs):
        if len(grabbed) == frames_before:
            os.kill(os.getpid(), stop)  # the CLI's handler raises at the next line
        grabbed.append(True)
        grab(writer, **kwargs)

    monkeypatch.setattr(PillowWriter, "grab_frame", signalled_grab)
    # As started from a terminal, even under a runner that ignores SIGINT (a background job).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    np.savez_compressed(tmp_path / "trace.npz", **trace)
    capsys.readouterr()
    try:
        status = main(["replay", str(tmp_path / "trace.npz"), "--gif", str(tmp_path / "r.gif")])
    finally:
        signal.signal(signal.SIGINT, previous)
    assert status == 128 + stop
    assert capsys.readouterr().err == "attentional: interrupted\n"
    assert len(grabbed) == frames_before  # stopped at once, not after every frame
    assert sorted(path.name for path in tmp_path.iterdir()) == ["trace.npz"]  # no temporary


def test_the_stations_are_drawn_and_each_need_is_in_the_title(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    from tests.viz.conftest import STATIONS, make_need_trace

    trace = make_need_trace()
    px = 10
    image = FrameRenderer(trace, px).render(0)
    row, col = STATIONS["W"]
    assert tuple(image[row * px + 5, col * px + 5]) == RGB[ObservedClass.STATION_W]
    row, col = STATIONS["F"]
    assert tuple(image[row * px + 5, col * px + 5]) == RGB[ObservedClass.STATION_F]
    titles: dict[int, str] = {}
    letters: list[str] = []

    def frames(writer, figure, tmp, shown, update, on_frame=None):  # what the writer would see
        letters.extend(text.get_text() for text in figure.axes[0].texts)
        for step in shown:
            update(int(step))
            titles[int(step)] = figure.texts[0].get_text()
        tmp.write_bytes(b"GIF89a")

    monkeypatch.setattr(animation, "_write_frames", frames)
    write_animation(trace, tmp_path / "needs.gif", stride=10)
    assert sorted(letters) == sorted("ABCWF")
    assert titles[10].startswith("step 10 of 29   energy ")
    assert "   water 40   food 60   " in titles[10]
    titles.clear()
    write_animation(make_trace(), tmp_path / "plain.gif", stride=10)  # a one-need world's
    assert titles[10].startswith("step 10 of 29   energy ") and "water" not in titles[10]
