"""``attentional replay``: a session trace as a page to play in the browser, a GIF or an MP4."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from attentional.errors import InputError, quoted
from attentional.viz.tables import plural


def _check_suffix(path: Path | None, option: str, suffix: str) -> None:
    if path is not None and path.suffix.lower() != suffix:
        raise InputError(
            option, f"expected a file name ending in {suffix}, not {quoted(str(path))}"
        )


def replay(
    trace: Annotated[Path, typer.Argument(help="A session trace (trace.npz of `simulate`).")],
    html: Annotated[
        Path | None,
        typer.Option("--html", help="Write the replay page here: one file, opens offline."),
    ] = None,
    gif: Annotated[Path | None, typer.Option("--gif", help="Write an animated GIF here.")] = None,
    mp4: Annotated[
        Path | None, typer.Option("--mp4", help="Write an MP4 here (needs ffmpeg).")
    ] = None,
    screenshot: Annotated[
        Path | None,
        typer.Option(
            "--screenshot",
            help="With --html: a PNG of the page at step --at (needs Playwright, Chromium).",
        ),
    ] = None,
    at: Annotated[int, typer.Option("--at", min=0, help="The step the screenshot shows.")] = 0,
    stride: Annotated[
        int | None,
        typer.Option(
            min=1, help="GIF/MP4: steps from one frame to the next (default: at most 300 frames)."
        ),
    ] = None,
    fps: Annotated[int, typer.Option(min=1, help="GIF/MP4: frames per second of the file.")] = 10,
    start: Annotated[int, typer.Option(min=0, help="GIF/MP4: the first step shown.")] = 0,
    stop: Annotated[
        int | None, typer.Option(min=1, help="GIF/MP4: the step before which frames end.")
    ] = None,
) -> None:
    """Show a session: the layout, the robot, the moving objects and every goal's attention."""
    from rich.console import Console

    from attentional.viz.replay import read_trace, write_replay_html

    if html is None and gif is None and mp4 is None:
        raise InputError("replay", "give at least one of --html OUT.html, --gif OUT.gif, --mp4")
    _check_suffix(html, "--html", ".html")
    _check_suffix(gif, "--gif", ".gif")
    _check_suffix(mp4, "--mp4", ".mp4")
    _check_suffix(screenshot, "--screenshot", ".png")
    if screenshot is not None and html is None:
        raise InputError("--screenshot", "takes a picture of the page: give --html OUT.html too")
    if mp4 is not None:
        from attentional.viz.animation import can_write_mp4

        if not can_write_mp4():
            raise InputError("--mp4", "needs ffmpeg, which is not installed here (use --gif)")
    arrays = read_trace(trace)
    if at >= len(arrays["energy"]):
        raise InputError("--at", f"step {at} is past the trace's last, {len(arrays['energy']) - 1}")
    console = Console(soft_wrap=True, highlight=False)
    if html is not None:
        write_replay_html(arrays, html)
        size = html.stat().st_size
        steps = plural(len(arrays["energy"]), "step")
        console.print(f"wrote {html} ({size / 1e6:.2f} MB, {steps})")
        if screenshot is not None:
            from attentional.viz.replay import screenshot as take_screenshot

            take_screenshot(html, screenshot, step=at)
            console.print(f"wrote {screenshot} (step {at})")
    for out in (gif, mp4):
        if out is None:
            continue
        from attentional.engine.progress import frames_progress
        from attentional.viz.animation import write_animation

        began = time.perf_counter()
        with frames_progress(out.suffix.lstrip(".") or "gif") as on_frame:
            frames = write_animation(
                arrays, out, fps=fps, stride=stride, start=start, stop=stop, on_frame=on_frame
            )
        console.print(
            f"wrote {out} ({plural(frames, 'frame')}, {out.stat().st_size / 1e6:.2f} MB, "
            f"{time.perf_counter() - began:.1f} s)"
        )
