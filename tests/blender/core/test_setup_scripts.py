"""scripts/install-deps.sh: quiet when all is present, the apt-get line when not root."""
import os
import stat
import subprocess

from conftest import SOURCE

SCRIPT = os.path.join(SOURCE, "scripts", "install-deps.sh")


def _fake_bin(tmp_path, uid, installed):
    """A PATH entry whose dpkg-query and id answer as we say."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    tools = {"dpkg-query": "echo %s" % ("installed" if installed else "not-installed"),
             "id": "echo %d" % uid,
             "apt-get": "echo APT-GET-CALLED \"$@\""}
    for name, body in tools.items():
        path = bin_dir / name
        path.write_text("#!/bin/sh\n%s\n" % body)
        path.chmod(path.stat().st_mode | stat.S_IEXEC)
    return dict(os.environ, PATH="%s:%s" % (bin_dir, os.environ["PATH"]))


def test_quiet_when_everything_is_installed(tmp_path):
    out = subprocess.run([SCRIPT], env=_fake_bin(tmp_path, 1000, True), capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout == "" and out.stderr == ""


def test_non_root_prints_the_apt_get_line(tmp_path):
    out = subprocess.run([SCRIPT], env=_fake_bin(tmp_path, 1000, False), capture_output=True, text=True)
    assert out.returncode != 0
    assert "apt-get install -y --no-install-recommends" in out.stderr and "blender" in out.stderr
    assert "APT-GET-CALLED" not in out.stdout


def test_root_installs_what_is_missing(tmp_path):
    out = subprocess.run([SCRIPT], env=_fake_bin(tmp_path, 0, False), capture_output=True, text=True)
    assert out.returncode == 0
    assert "APT-GET-CALLED update" in out.stdout and "installing" in out.stdout
