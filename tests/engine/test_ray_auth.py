"""Where the driver's Ray token comes from, and the lines for what is wrong with it (no Ray)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from attentional.engine.ray_auth import (
    check_version,
    cluster_token,
    driver_environment,
    head_environment,
    local_driver_changes,
    new_token,
    refused,
)
from attentional.errors import InputError

ADDRESS = "127.0.0.1:6379"
"""An address to name in messages: nothing here connects to it."""


@pytest.fixture
def home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A home folder of no Ray token, and none of Ray's variables set."""
    for name in ("RAY_AUTH_MODE", "RAY_AUTH_TOKEN", "RAY_AUTH_TOKEN_PATH"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    return tmp_path


def test_a_new_token_is_64_hex_digits_for_its_owner_only(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    paths = [new_token(tmp_path / "a"), new_token(tmp_path / "b")]
    assert all(path.stat().st_mode & 0o777 == 0o600 for path in paths)
    tokens = [path.read_text("ascii") for path in paths]
    assert all(len(token) == 64 and int(token, 16) >= 0 for token in tokens)
    assert tokens[0] != tokens[1]
    with pytest.raises(FileExistsError):  # never written over
        new_token(tmp_path / "a")


def test_the_head_gets_token_mode_and_path_and_never_a_token_of_the_environment() -> None:
    base = {"PATH": "/bin", "RAY_AUTH_TOKEN": "another", "RAY_AUTH_MODE": "off"}
    environment = head_environment(base, Path("/tmp/x/token"))
    assert environment == {
        "PATH": "/bin",
        "RAY_AUTH_MODE": "token",
        "RAY_AUTH_TOKEN_PATH": "/tmp/x/token",
    }
    assert base["RAY_AUTH_TOKEN"] == "another"  # the caller's is left as it was


def test_the_driver_environment_is_restored_afterwards(home: Path) -> None:
    os.environ["RAY_AUTH_TOKEN"] = "the user's"
    with driver_environment(local_driver_changes(Path("/tmp/x/token"))):
        assert os.environ["RAY_AUTH_MODE"] == "token"
        assert os.environ["RAY_AUTH_TOKEN_PATH"] == "/tmp/x/token"
        assert "RAY_AUTH_TOKEN" not in os.environ
    assert os.environ["RAY_AUTH_TOKEN"] == "the user's"
    assert "RAY_AUTH_MODE" not in os.environ and "RAY_AUTH_TOKEN_PATH" not in os.environ


def test_the_driver_always_speaks_token_mode(home: Path) -> None:
    os.environ["RAY_AUTH_TOKEN"] = "t"
    assert cluster_token(ADDRESS) == ("RAY_AUTH_TOKEN", {"RAY_AUTH_MODE": "token"})
    os.environ["RAY_AUTH_MODE"] = "Token"
    assert cluster_token(ADDRESS) == ("RAY_AUTH_TOKEN", {"RAY_AUTH_MODE": "token"})


@pytest.mark.parametrize("mode", ["off", "none", "k8s"])
def test_any_other_mode_is_refused_in_one_line_not_followed(home: Path, mode: str) -> None:
    os.environ["RAY_AUTH_TOKEN"] = "t"
    os.environ["RAY_AUTH_MODE"] = mode
    with pytest.raises(InputError) as caught:
        cluster_token(ADDRESS)
    assert str(caught.value) == (
        f"--address {ADDRESS}: RAY_AUTH_MODE is {mode!r} here, and this package connects to"
        " Ray only with token authentication: unset RAY_AUTH_MODE, and copy the output of"
        " 'ray get-auth-token' on the cluster's head to ~/.ray/auth_token (or to a file"
        " RAY_AUTH_TOKEN_PATH names); a new cluster's token is made by 'ray get-auth-token"
        " --generate' before 'ray start'"
    )


def test_the_token_sources_in_ray_s_order(home: Path) -> None:
    default = home / ".ray" / "auth_token"
    default.parent.mkdir()
    default.write_text("from home\n", "utf-8")
    assert cluster_token(ADDRESS)[0] == "~/.ray/auth_token"
    named = home / "named"
    named.write_text("named", "utf-8")
    os.environ["RAY_AUTH_TOKEN_PATH"] = str(named)
    assert cluster_token(ADDRESS)[0] == f"RAY_AUTH_TOKEN_PATH={named}"
    os.environ["RAY_AUTH_TOKEN"] = "direct"
    assert cluster_token(ADDRESS)[0] == "RAY_AUTH_TOKEN"
    os.environ["RAY_AUTH_TOKEN"] = " "  # blank: as if unset
    assert cluster_token(ADDRESS)[0] == f"RAY_AUTH_TOKEN_PATH={named}"


def test_no_token_is_one_line_naming_where_it_was_looked_for(home: Path) -> None:
    (home / ".ray").mkdir()
    (home / ".ray" / "auth_token").write_text("\n", "utf-8")  # empty: no token
    with pytest.raises(InputError) as caught:
        cluster_token(ADDRESS)
    line = str(caught.value)
    assert line.startswith(f"--address {ADDRESS}: no Ray token found (RAY_AUTH_TOKEN,")
    assert "'ray get-auth-token --generate'" in line and "\n" not in line


@pytest.mark.parametrize(
    ("content", "problem"),
    [(None, "cannot read a token there (No such file or directory)"), ("", "the file is empty")],
)
def test_a_named_token_file_must_hold_a_token(
    home: Path, content: str | None, problem: str
) -> None:
    named = home / "token"
    if content is not None:
        named.write_text(content, "utf-8")
    os.environ["RAY_AUTH_TOKEN_PATH"] = str(named)
    with pytest.raises(InputError, match=re.escape(f"RAY_AUTH_TOKEN_PATH={named}: {problem};")):
        cluster_token(ADDRESS)


def test_ray_s_refusals_as_lines() -> None:
    wrong = ConnectionError("RPC error: InvalidAuthToken: Authentication token is missing")
    assert refused("RAY_AUTH_TOKEN", wrong).startswith(
        "the cluster refused the token of RAY_AUTH_TOKEN: copy the output of 'ray get-auth-token'"
    )
    other = ConnectionError("something new\nsecond line")
    assert refused("X", other) == "Ray's token authentication failed (something new)"


@pytest.mark.parametrize(
    ("version", "old"),
    [("2.9.3", True), ("2.51.2", True), ("2.52.0", False), ("2.61.0", False), ("3.0.0rc1", False)],
)
def test_a_ray_without_tokens_is_refused(version: str, old: bool) -> None:
    reason = check_version(version)
    assert (reason is not None) == old
    if old:
        assert reason == (
            f"Ray {version} has no token authentication, which this package always uses:"
            " install Ray 2.52 or newer (pip install -e '.[ray]')"
        )
