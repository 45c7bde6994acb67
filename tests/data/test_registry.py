"""The data registry: manifests, `data add/verify/remove`, hostile archives, and `data fetch`
against a real HTTP server on 127.0.0.1 (DESIGN §8)."""

from __future__ import annotations

import hashlib
import http.server
import io
import json
import os
import tarfile
import threading
import zipfile
from pathlib import Path
from typing import ClassVar

import pytest

from hri_workbench.cli import main
from hri_workbench.data import archives
from hri_workbench.data.archives import UnsafeArchiveError, unpack
from hri_workbench.data.registry import (
    ChecksumError,
    ManifestError,
    NotRegisteredError,
    Registry,
    read_manifest,
)

PAYLOAD = {"toy/a.txt": b"alpha\n", "toy/sub/b.txt": b"beta\n" * 100}


def _zip(path: Path, members: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return path


def _tar(path: Path, members: dict[str, bytes]) -> Path:
    with tarfile.open(path, "w:gz") as tf:
        for name, data in members.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tf.addfile(info, io.BytesIO(data))
    return path


def _sha(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _manifest(folder: Path, name="toy", *, sha256=None, unpack="zip", url=None, file="toy.zip"):
    folder.mkdir(parents=True, exist_ok=True)
    known = sha256 is not None
    lines = [
        f'name = "{name}"',
        'title = "A toy data set"',
        'homepage = "https://example.org/toy"',
        'licence = "test fixture; redistributable"',
        "redistributable = true",
        'citation = "Nobody, 2024"',
        'loader = "hri_toy_loader:load"',
        'layout = "toy/a.txt and toy/sub/b.txt"',
        "[[files]]",
        f'path = "{file}"',
        f'sha256 = "{sha256 if known else "UNKNOWN-set-at-registration"}"',
        f"sha256_known = {'true' if known else 'false'}",
        f'unpack = "{unpack}"',
    ]
    if url:
        lines.append(f'url = "{url}"')
    path = folder / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


_TOY_LOADER = """
from pathlib import Path


def load(root):
    return sorted(p.relative_to(root).as_posix() for p in Path(root).rglob("*") if p.is_file())
"""


@pytest.fixture(autouse=True)
def _toy_loader(tmp_path_factory, monkeypatch):
    """The toy manifests' loader, ``hri_toy_loader:load``: the files under the data folder."""
    folder = tmp_path_factory.mktemp("loader")
    (folder / "hri_toy_loader.py").write_text(_TOY_LOADER)
    monkeypatch.syspath_prepend(str(folder))


@pytest.fixture
def toy_zip(tmp_path):
    return _zip(tmp_path / "toy.zip", PAYLOAD)


def _leftovers(root: Path) -> list[str]:
    return sorted(p.name for p in root.iterdir()) if root.exists() else []


# -- manifests -------------------------------------------------------------------------------


def test_manifest_errors_name_file_and_key(tmp_path):
    path = _manifest(tmp_path / "m")
    text = path.read_text()
    bad = tmp_path / "m" / "toy.toml"
    bad.write_text(text.replace('title = "A toy data set"\n', ""))
    with pytest.raises(ManifestError, match=r"toy\.toml.*missing key 'title'"):
        read_manifest(bad)
    bad.write_text(text + 'colour = "blue"\n')
    with pytest.raises(ManifestError, match=r"toy\.toml.*unknown key 'colour'"):
        read_manifest(bad)
    bad.write_text(text.replace("redistributable = true", 'redistributable = "yes"'))
    with pytest.raises(ManifestError, match=r"key 'redistributable' must be true or false"):
        read_manifest(bad)
    bad.write_text(text.replace('unpack = "zip"', 'unpack = "rar"'))
    with pytest.raises(ManifestError, match=r"\[\[files\]\] entry 1.*'unpack'"):
        read_manifest(bad)
    bad.write_text(
        text.replace("sha256_known = false", "sha256_known = true")
    )  # a placeholder is not a hash
    with pytest.raises(ManifestError, match=r"'sha256' must be 64"):
        read_manifest(bad)
    bad.write_text(text.replace("[[files]]", "[[files]"))
    with pytest.raises(ManifestError, match=r"toy\.toml: not a valid TOML"):
        read_manifest(bad)
    other = tmp_path / "m" / "other.toml"
    other.write_text(text)
    with pytest.raises(ManifestError, match=r"key 'name' is 'toy' but the file is 'other.toml'"):
        read_manifest(other)


# -- add / verify / remove -------------------------------------------------------------------


def test_add_verify_load_remove(tmp_path, toy_zip):
    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m", sha256=_sha(toy_zip)).parent)
    assert not reg.is_registered("toy")
    with pytest.raises(NotRegisteredError, match="hri-workbench data add toy"):
        reg.path("toy")
    record = reg.add("toy", toy_zip)
    assert record["files"][0]["sha256"] == _sha(toy_zip)
    assert record["files"][0]["sha256_published"] is True
    assert reg.load("toy") == sorted(PAYLOAD)
    prov = json.loads((tmp_path / "reg" / "toy" / "provenance.json").read_text())
    assert prov["n_files"] == 2 and prov["tree_sha256"] == record["tree_sha256"]
    assert reg.verify("toy")["ok"]
    (reg.path("toy") / "toy" / "a.txt").write_bytes(b"tampered\n")
    result = reg.verify("toy")
    assert not result["ok"] and "changed" in result["problems"][0]
    reg.remove("toy")
    assert not reg.is_registered("toy") and _leftovers(tmp_path / "reg") == []


def test_unknown_hash_is_recorded_and_checked_later(tmp_path, toy_zip):
    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m").parent)
    record = reg.add("toy", toy_zip)
    assert record["files"][0]["sha256_published"] is False
    assert record["files"][0]["sha256"] == _sha(toy_zip)
    toy_zip.write_bytes(toy_zip.read_bytes() + b"junk")
    result = reg.verify("toy")
    assert not result["ok"] and record["files"][0]["sha256"] in result["problems"][0]


def test_wrong_checksum_refused_with_both_hashes_before_unpacking(tmp_path, toy_zip, monkeypatch):
    expected = "0" * 64
    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m", sha256=expected).parent)
    calls = []
    monkeypatch.setattr("hri_workbench.data.registry.unpack", lambda *a: calls.append(a))
    with pytest.raises(ChecksumError) as info:
        reg.add("toy", toy_zip)
    assert expected in str(info.value) and _sha(toy_zip) in str(info.value)
    assert calls == [] and _leftovers(tmp_path / "reg") == []


def test_interrupted_unpack_leaves_nothing(tmp_path, toy_zip, monkeypatch):
    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m", sha256=_sha(toy_zip)).parent)
    reg.add("toy", toy_zip)  # an earlier registration must survive a failed re-add
    before = (tmp_path / "reg" / "toy" / "provenance.json").read_text()
    real = archives._copy_zip_member
    done = []

    def copy_then_fail(archive, info, target):
        if done:
            raise OSError("disk full (simulated, mid-unpack)")
        real(archive, info, target)
        done.append(target)

    monkeypatch.setattr(archives, "_copy_zip_member", copy_then_fail)
    with pytest.raises(OSError, match="mid-unpack"):
        reg.add("toy", toy_zip)
    assert done, "the failure came after a member was written"
    assert _leftovers(tmp_path / "reg") == ["toy"]
    assert (tmp_path / "reg" / "toy" / "provenance.json").read_text() == before
    monkeypatch.undo()
    assert reg.verify("toy")["ok"]


def test_add_folder_of_unpacked_files(tmp_path):
    src = tmp_path / "unpacked"
    for name, data in PAYLOAD.items():
        (src / name).parent.mkdir(parents=True, exist_ok=True)
        (src / name).write_bytes(data)
    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m").parent)
    reg.add("toy", src)
    assert reg.load("toy") == sorted(PAYLOAD)
    os.symlink("/etc/passwd", src / "toy" / "link")
    with pytest.raises(ValueError, match="symbolic link"):
        reg.add("toy", src)


# -- hostile archives ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name",
    ["../evil.txt", "toy/../../evil.txt", "/tmp/evil.txt", "C:\\evil.txt", "..\\evil.txt"],
)
def test_zip_traversal_and_absolute_refused(tmp_path, name):
    bad = tmp_path / "bad.zip"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("toy/ok.txt", b"ok")
        info = zipfile.ZipInfo("x")
        info.filename = name  # ZipInfo() would clean the name; a hostile archive does not
        zf.writestr(info, b"evil")
    dest = tmp_path / "out"
    with pytest.raises(UnsafeArchiveError, match="refused"):
        unpack(bad, "zip", dest)
    assert list(dest.rglob("*")) == []
    assert not (tmp_path / "evil.txt").exists()


def test_zip_symlink_refused(tmp_path):
    bad = tmp_path / "link.zip"
    with zipfile.ZipFile(bad, "w") as zf:
        info = zipfile.ZipInfo("toy/link")
        info.external_attr = 0o120777 << 16
        zf.writestr(info, "/etc/passwd")
    with pytest.raises(UnsafeArchiveError, match="symbolic link"):
        unpack(bad, "zip", tmp_path / "out")
    assert list((tmp_path / "out").rglob("*")) == []


def _tar_member(path, info, data=b""):
    with tarfile.open(path, "w") as tf:
        ok = tarfile.TarInfo("toy/ok.txt")
        ok.size = 2
        tf.addfile(ok, io.BytesIO(b"ok"))
        tf.addfile(info, io.BytesIO(data) if info.isfile() else None)
    return path


def _tarinfo(name, kind=tarfile.REGTYPE, linkname="", size=0):
    info = tarfile.TarInfo(name)
    info.type, info.linkname, info.size = kind, linkname, size
    return info


@pytest.mark.parametrize(
    "info",
    [
        _tarinfo("../evil.txt", size=4),
        _tarinfo("/tmp/evil-abs.txt", size=4),
        _tarinfo("toy/link", tarfile.SYMTYPE, "../../etc/passwd"),
        _tarinfo("toy/abslink", tarfile.SYMTYPE, "/etc/passwd"),
        _tarinfo("toy/hard", tarfile.LNKTYPE, "../../etc/passwd"),
        _tarinfo("toy/dev", tarfile.CHRTYPE),
        _tarinfo("toy/fifo", tarfile.FIFOTYPE),
    ],
    ids=["traversal", "absolute", "symlink-out", "symlink-abs", "hardlink-out", "device", "fifo"],
)
def test_tar_hostile_members_refused(tmp_path, info):
    bad = _tar_member(tmp_path / "bad.tar", info, b"evil")
    dest = tmp_path / "out"
    with pytest.raises(UnsafeArchiveError, match="refused"):
        unpack(bad, "tar", dest)
    assert list(dest.rglob("*")) == []  # checked before anything is extracted


def test_hostile_archive_not_registered(tmp_path):
    bad = _tar_member(tmp_path / "toy.tgz", _tarinfo("../evil.txt", size=4), b"evil")
    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m", unpack="tar", file="toy.tgz").parent)
    with pytest.raises(UnsafeArchiveError):
        reg.add("toy", bad)
    assert _leftovers(tmp_path / "reg") == []


def test_tar_ok(tmp_path):
    good = _tar(tmp_path / "toy.tgz", PAYLOAD)
    unpack(good, "tar", tmp_path / "out")
    assert (tmp_path / "out" / "toy" / "sub" / "b.txt").read_bytes() == PAYLOAD["toy/sub/b.txt"]


# -- fetch against a real HTTP server --------------------------------------------------------


class _Handler(http.server.BaseHTTPRequestHandler):
    body = b""
    cut_after: int | None = None  # close the connection after this many bytes of the body
    requests: ClassVar[list] = []

    def log_message(self, *args):  # quiet
        pass

    def do_HEAD(self):
        self.send_response(200)
        self.send_header("Content-Length", str(len(self.body)))
        self.end_headers()

    def do_GET(self):
        body, start = self.body, 0
        rng = self.headers.get("Range")
        type(self).requests.append(rng)
        if rng and rng.startswith("bytes="):
            start = int(rng[6:].split("-")[0])
            self.send_response(206)
            self.send_header("Content-Range", f"bytes {start}-{len(body) - 1}/{len(body)}")
        else:
            self.send_response(200)
        self.send_header("Content-Length", str(len(body) - start))
        self.end_headers()
        chunk = body[start:]
        if self.cut_after is not None:
            self.wfile.write(chunk[: self.cut_after])
            self.wfile.flush()
            self.close_connection = True
            self.connection.shutdown(2)
            return
        self.wfile.write(chunk)


@pytest.fixture
def server(toy_zip):
    handler = type("H", (_Handler,), {"body": toy_zip.read_bytes(), "requests": []})
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield handler, f"http://127.0.0.1:{httpd.server_address[1]}/toy.zip"
    httpd.shutdown()
    httpd.server_close()


def test_fetch_ok_through_cli(tmp_path, toy_zip, server, capsys):
    _, url = server
    manifests = _manifest(tmp_path / "m", sha256=_sha(toy_zip), url=url).parent
    args = ["--root", str(tmp_path / "reg"), "--manifests", str(manifests)]
    assert main(["data", "fetch", "toy", "--quiet", *args]) == 0
    assert "registered 'toy'" in capsys.readouterr().out
    assert Registry(tmp_path / "reg", manifests).load("toy") == sorted(PAYLOAD)
    assert main(["data", "verify", "toy", *args]) == 0
    assert main(["data", "list", *args]) == 0
    assert "yes" in capsys.readouterr().out
    assert main(["data", "remove", "toy", *args]) == 0
    assert main(["data", "verify", "toy", *args]) == 2
    assert "not registered" in capsys.readouterr().err


def test_fetch_wrong_hash_refused(tmp_path, toy_zip, server, capsys):
    _, url = server
    expected = "f" * 64
    manifests = _manifest(tmp_path / "m", sha256=expected, url=url).parent
    reg = Registry(tmp_path / "reg", manifests)
    with pytest.raises(ChecksumError) as info:
        reg.fetch("toy")
    assert expected in str(info.value) and _sha(toy_zip) in str(info.value)
    assert not reg.is_registered("toy")
    downloads = tmp_path / "reg" / ".downloads" / "toy"
    assert not (downloads / "toy.zip").exists()
    args = ["--root", str(tmp_path / "reg"), "--manifests", str(manifests)]
    assert main(["data", "fetch", "toy", "--quiet", *args]) == 2
    assert expected in capsys.readouterr().err


def test_fetch_interrupted_then_resumed(tmp_path, toy_zip, server):
    handler, url = server
    manifests = _manifest(tmp_path / "m", sha256=_sha(toy_zip), url=url).parent
    reg = Registry(tmp_path / "reg", manifests)
    handler.cut_after = 100
    with pytest.raises(Exception):  # noqa: B017 - requests' error for a body cut short
        reg.fetch("toy", timeout=5)
    assert not reg.is_registered("toy")
    assert not (tmp_path / "reg" / "toy").exists()
    part = tmp_path / "reg" / ".downloads" / "toy" / ".partial" / "toy.zip.part"
    assert part.stat().st_size == 100
    handler.cut_after = None
    reg.fetch("toy", timeout=5)
    assert handler.requests[-1] == "bytes=100-"
    assert reg.load("toy") == sorted(PAYLOAD) and reg.verify("toy")["ok"]
    assert not part.exists()


def test_fetch_without_url(tmp_path):
    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m").parent)
    with pytest.raises(ValueError, match="has a public URL"):
        reg.fetch("toy")


def test_choose(tmp_path, toy_zip, monkeypatch):
    from hri_workbench.data import choose

    reg = Registry(tmp_path / "reg", _manifest(tmp_path / "m", sha256=_sha(toy_zip)).parent)
    monkeypatch.delenv("HRI_DATASET_TOY", raising=False)
    assert not choose("toy", registry=reg).real
    assert "synthetic analogue of A toy data set" in str(choose("toy", registry=reg))
    with pytest.raises(ValueError, match="neither 'synthetic' nor 'toy'"):
        choose("toy", "biwi", registry=reg)
    monkeypatch.setenv("HRI_DATASET_TOY", "toy")
    with pytest.raises(NotRegisteredError, match=r"\$HRI_DATASET_TOY"):
        choose("toy", registry=reg)
    reg.add("toy", toy_zip)
    chosen = choose("toy", registry=reg)
    assert chosen.real and chosen.load() == sorted(PAYLOAD)
    assert chosen.metrics()["files"] == {"toy.zip": _sha(toy_zip)}
    assert not choose("toy", "synthetic", registry=reg).real  # the notebook's DATASET wins


def test_choose_synthetic_needs_no_manifests(tmp_path, monkeypatch):
    from hri_workbench.data import choose

    monkeypatch.setenv("HRI_MANIFESTS", str(tmp_path / "nowhere"))
    monkeypatch.delenv("HRI_DATASET_BIWI", raising=False)
    assert choose("biwi").name == "synthetic"
    with pytest.raises(FileNotFoundError, match="no manifests folder"):
        choose("biwi", "biwi")


def test_cli_add_info_list(tmp_path, toy_zip, capsys):
    manifests = _manifest(tmp_path / "m", sha256=_sha(toy_zip)).parent
    args = ["--root", str(tmp_path / "reg"), "--manifests", str(manifests)]
    assert main(["data", "add", "toy", str(toy_zip), *args]) == 0
    assert "matches the manifest" in capsys.readouterr().out
    assert main(["data", "info", "toy", *args]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["registered"] and info["provenance"]["files"][0]["sha256"] == _sha(toy_zip)
    assert main(["data", "info", "nothing", *args]) == 2
    assert "no manifest named 'nothing'" in capsys.readouterr().err
    assert main(["data", "add", "toy", str(tmp_path / "missing.zip"), *args]) == 2
    assert "no such file or folder" in capsys.readouterr().err
