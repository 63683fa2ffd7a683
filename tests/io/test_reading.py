"""Reading a file safely (generator/io/reading.py): only a regular file, within its cap, is read; a FIFO,
a device, a folder or a socket is refused at once; links are followed to regular files only; JSON is
refused beyond its nesting depth and with a non-finite number, by key path."""

import os
import socket
import threading

import pytest

from generator.errors import HemospiceError, InputError
from generator.io import reading, tomlfile


def read_within(path, seconds=10, max_bytes=1000):
    """reading.read_bytes in a thread: a FIFO that is waited on fails the test instead of hanging it."""
    out = {}

    def go():
        try:
            out["data"] = reading.read_bytes(path, max_bytes)
        except Exception as exc:  # noqa: BLE001 (handed to the test)
            out["error"] = exc

    t = threading.Thread(target=go, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"reading {path} did not return within {seconds} s (waited on a FIFO?)"
    return out


def test_a_regular_file_and_a_link_to_one_are_read(tmp_path):
    (tmp_path / "a.txt").write_bytes(b"abc")
    (tmp_path / "link.txt").symlink_to(tmp_path / "a.txt")
    assert reading.read_bytes(tmp_path / "a.txt", 3) == b"abc"
    assert reading.read_bytes(tmp_path / "link.txt", 3) == b"abc"  # symbolic links: followed to a regular file


@pytest.mark.parametrize("kind,reason", [
    ("fifo", "not a regular file (a FIFO, a named pipe)"),
    ("device", "not a regular file (a device)"),
    ("folder", "a folder"),
    ("socket", "not a regular file (a socket)"),
    ("missing", "missing"),
    ("dangling", "a symbolic link to nothing"),
    ("link_to_fifo", "not a regular file (a FIFO, a named pipe)"),
    ("link_to_device", "not a regular file (a device)"),
    ("link_to_folder", "a folder"),
    ("big", "file larger than 1000 bytes"),
])
def test_anything_but_a_regular_file_within_its_cap_is_refused_at_once(tmp_path, kind, reason):
    path = tmp_path / "x"
    if kind in ("fifo", "link_to_fifo"):
        os.mkfifo(tmp_path / "fifo")
    if kind == "fifo":
        path = tmp_path / "fifo"
    elif kind == "device":
        path = "/dev/zero"
    elif kind == "folder":
        path.mkdir()
    elif kind == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(path))
    elif kind == "dangling":
        path.symlink_to(tmp_path / "nothing")
    elif kind.startswith("link_to_"):
        path.symlink_to({"link_to_fifo": tmp_path / "fifo", "link_to_device": "/dev/zero",
                         "link_to_folder": tmp_path}[kind])
    elif kind == "big":
        path.write_bytes(b"1" * 1001)
    out = read_within(path)
    assert isinstance(out.get("error"), reading.NotReadable), out
    assert out["error"].reason == reason
    assert str(out["error"]) == f"cannot read {path}: {reason}"


def test_a_file_that_grows_past_its_cap_is_not_read_whole(tmp_path, monkeypatch):
    path = tmp_path / "grows"
    path.write_bytes(b"1" * 10)
    real = os.fstat

    def fstat_then_grow(fd):  # the file grows between the check of its size and the read
        st = real(fd)
        with open(path, "ab") as fh:
            fh.write(b"2" * 5000)
        return st

    monkeypatch.setattr(reading.os, "fstat", fstat_then_grow)
    with pytest.raises(reading.NotReadable, match="file larger than 1000 bytes"):
        reading.read_bytes(path, 1000)


def test_a_fifo_swapped_in_after_the_check_is_refused_not_waited_on(tmp_path, monkeypatch):
    path = tmp_path / "f"
    path.write_text("ok")
    real = os.open

    def swap_then_open(p, flags, *a):  # between the stat and the open, the file becomes a FIFO
        os.unlink(path)
        os.mkfifo(path)
        return real(p, flags, *a)

    monkeypatch.setattr(reading.os, "open", swap_then_open)
    out = read_within(path)
    assert isinstance(out.get("error"), reading.NotReadable), out
    assert out["error"].reason == "not a regular file (a FIFO, a named pipe)"


def test_a_scenario_that_is_a_fifo_or_a_link_to_a_device_is_our_error(tmp_path):
    os.mkfifo(tmp_path / "s.toml")
    (tmp_path / "z.toml").symlink_to("/dev/zero")
    for name in ("s.toml", "z.toml"):
        with pytest.raises(InputError, match=r"not a scenario file \(a regular file of at most 1000000 bytes\)"):
            tomlfile.read(tmp_path / name, "scenario")
    (tmp_path / "d.toml").symlink_to(tmp_path / "nothing")
    with pytest.raises(InputError, match="not a scenario file .*: a symbolic link to nothing"):
        tomlfile.read(tmp_path / "d.toml", "scenario")


def test_json_nesting_is_bounded_before_it_is_parsed():
    deep = "[" * 5000 + "]" * 5000  # Python's parser recursed once a level: RecursionError
    with pytest.raises(HemospiceError, match=r"^s.json is nested deeper than 32 levels \(MAX_JSON_DEPTH in "
                                             r"generator/io/reading.py\): not a file hemospice wrote$"):
        reading.load_json(deep, "s.json")
    assert reading.load_json("[" * 32 + "]" * 32, "s.json") is not None  # the limit itself is accepted
    with pytest.raises(HemospiceError, match="nested deeper than 32"):
        reading.load_json("[" * 33 + "]" * 33, "s.json")
    # brackets inside strings (escaped quotes too) are no nesting
    assert reading.load_json(r'{"a": "[[[[\"[[[[' + "[" * 100 + '"}', "s.json") == {"a": '[[[["[[[[' + "[" * 100}
    assert reading.json_depth('{"a": {"b": [1, {"c": 2}]}}') == 4


@pytest.mark.parametrize("text,key,value", [
    ('{"aorta_systolic_mmhg": NaN}', "aorta_systolic_mmhg", "nan"),
    ('{"a": 1, "valves": {"aortic": {"regurgitant_fraction": Infinity}}}', "valves.aortic.regurgitant_fraction", "inf"),
    ('{"x": [1, 2, -Infinity]}', "x.2", "-inf"),
    ('{"cardiac_output_ml_s": 1e999}', "cardiac_output_ml_s", "inf"),
])
def test_a_non_finite_number_in_json_is_refused_by_its_key(text, key, value):
    with pytest.raises(HemospiceError) as e:
        reading.load_json(text, "summary.json")
    assert str(e.value) == f"summary.json: '{key}' is not a finite number (value '{value}'): not a value hemospice writes"


def test_json_that_is_not_json_is_our_error():
    with pytest.raises(HemospiceError, match=r"^s.json is not valid JSON \(Expecting"):
        reading.load_json("{", "s.json")


def test_calibrate_write_reads_the_data_files_only_if_regular(data_copy):
    """calibrate --write reads the data files again to write them: a FIFO there now is our error, not a wait."""
    from generator.model import data
    from generator.studies import calibrate

    ds = data.load(data_copy)
    (data_copy / "model.csv").unlink()
    os.mkfifo(data_copy / "model.csv")
    out = {}

    def go():
        try:
            calibrate.write(ds, calibrate.current(ds), data_copy)
        except Exception as exc:  # noqa: BLE001 (handed to the test)
            out["error"] = exc

    t = threading.Thread(target=go, daemon=True)
    t.start()
    t.join(20)
    assert not t.is_alive(), "calibrate.write waited on a FIFO"
    assert str(out["error"]) == f"cannot read {data_copy / 'model.csv'}: not a regular file (a FIFO, a named pipe)"
