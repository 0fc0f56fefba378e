"""The loopback federation's environment, without starting it (the deployment itself:
tests/test_deploy.py)."""

import shutil

from fogl.deploy.loopback import BIN, Loopback


def test_flower_finds_its_helper_commands_without_an_activated_environment(tmp_path, monkeypatch):
    # the SuperLink starts flower-superexec, a SuperNode flwr-clientapp, by name on PATH
    monkeypatch.setenv("PATH", "/usr/bin:/bin")
    fed = Loopback(tmp_path)
    for helper in ("flower-superexec", "flwr-clientapp", "flower-superlink", "flower-supernode"):
        assert shutil.which(helper, path=fed.env["PATH"]) == str(BIN / helper)
    assert (tmp_path / "certs" / "ca.crt").is_file()
