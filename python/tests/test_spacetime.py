"""Space-time OT: the CLI's report on the same .npy input; a translation's closed form; mass in every frame."""
import numpy as np
import pytest

import monge


def blobs(n=16):
    y, x = np.mgrid[0:n, 0:n] / n + 0.5 / n
    g = lambda cx: np.exp(-((x - cx) ** 2 + (y - 0.5) ** 2) / 0.01)
    return np.ascontiguousarray(g(0.35)), np.ascontiguousarray(g(0.65))


@pytest.mark.parametrize("method,extra", [("bb", []), ("bb", ["--multilevel"]), ("fixed", []), ("evolving", [])])
def test_against_cli(cli, tmp_path, method, extra):
    a, b = blobs()
    np.save(tmp_path / "a.npy", a)
    np.save(tmp_path / "b.npy", b)
    r = cli("spacetime", "--from", tmp_path / "a.npy", "--to", tmp_path / "b.npy", "--frames", 8, "--method", method,
            *extra)
    s = monge.spacetime(a, b, frames=8, method=method, multilevel=bool(extra))
    for k in ("w2_squared", "action", "iterations", "converged", "continuity_residual", "grid", "method",
              "support_cells", "support_updates", "levels"):
        assert s.report.get(k) == r.get(k), k
    assert set(s.report) == set(r)


def test_translation_and_frames():
    x = (np.arange(64) + 0.5) / 64
    a, b = np.exp(-(x - 0.3) ** 2 / 0.004), np.exp(-(x - 0.7) ** 2 / 0.004)
    s = monge.spacetime(a, b, frames=16)
    assert s.frames.shape == (17, 64)
    assert abs(s.w2_squared - 0.16) < 0.01
    # The frames are densities of the same mass (normalised to 1 on the unit interval: mean 1).
    assert np.allclose(s.frames.mean(axis=1), 1, atol=1e-6)
    # The mean position moves linearly from 0.3 to 0.7.
    mean = (s.frames * x).sum(axis=1) / s.frames.sum(axis=1)
    assert np.allclose(mean, np.linspace(0.3, 0.7, 17), atol=0.01)


def test_errors():
    a, b = blobs()
    with pytest.raises(monge.InputError, match="the densities must have the same size"):
        monge.spacetime(a, b[:8].copy())
    with pytest.raises(monge.InputError, match="method"):
        monge.spacetime(a, b, method="sqp")
    with pytest.raises(monge.InputError, match="rho1: expected a C-contiguous"):
        monge.spacetime(a, np.asfortranarray(b))


def test_unconverged_result_or_error():
    a, b = blobs()
    r = monge.spacetime(a, b, frames=4, iterations=2)
    assert not r.converged and r.report["iterations"] == 2
    with pytest.raises(monge.ConvergenceError, match="unconverged"):
        monge.spacetime(a, b, frames=4, iterations=2, raise_on_unconverged=True)


@pytest.mark.parametrize("method,phases", [("bb", {"bb"}), ("fixed", {"descent"}), ("evolving", {"bb", "support"}),
                                           ("evolving-descent", {"support"})])
def test_progress_and_its_errors(method, phases):
    a, b = blobs()
    logs = []
    s = monge.spacetime(a, b, frames=8, method=method, iterations=30, progress=logs.append)
    assert logs and {log["phase"] for log in logs} == phases
    for phase in phases:
        its = [log["iteration"] for log in logs if log["phase"] == phase]
        assert its == sorted(set(its)), its
    assert all(np.isfinite(log["action"]) for log in logs)
    if method.startswith("evolving"):
        support = [log for log in logs if log["phase"] == "support"]
        assert len(support) == s.report["support_updates"] and support[0]["iteration"] == 1
        assert support[-1]["support_cells"] == s.report["support_cells"]
    else:
        assert all(log["stationarity"] is not None and log["support_cells"] is None for log in logs)

    def boom(_):
        raise KeyError("stop")

    with pytest.raises(KeyError, match="stop"):
        monge.spacetime(a, b, frames=8, method=method, iterations=30, progress=boom)


def test_support_masks_against_cli(cli, tmp_path):
    # Two disks (compactly supported, so inside the band) and a band of allowed rows around their path, as a
    # boolean array here and a .npy for the CLI.
    n = 16
    y, x = np.mgrid[0:n, 0:n] / n + 0.5 / n
    disk = lambda cx: np.ascontiguousarray((((x - cx) ** 2 + (y - 0.5) ** 2) < 0.15 ** 2).astype(np.float64))
    a, b = disk(0.35), disk(0.65)
    rows = (np.arange(n) + 0.5) / n
    allowed = np.broadcast_to(((rows > 0.25) & (rows < 0.75))[:, None], (n, n))
    for name, v in (("a", a), ("b", b), ("m", allowed.astype(np.float64))):
        np.save(tmp_path / f"{name}.npy", v)
    r = cli("spacetime", "--from", tmp_path / "a.npy", "--to", tmp_path / "b.npy", "--frames", 6, "--method", "fixed",
            "--support-constraint", tmp_path / "m.npy")
    s = monge.spacetime(a, b, frames=6, method="fixed", allowed=allowed)
    free = monge.spacetime(a, b, frames=6, method="fixed")
    for k in ("w2_squared", "action", "iterations", "converged", "continuity_residual", "grid"):
        assert s.report[k] == r[k], k
    assert s.report["w2_squared"] != free.report["w2_squared"]
    # The same mask given over the space-time grid (frames first) is the same constraint.
    st = monge.spacetime(a, b, frames=6, method="fixed", allowed=np.broadcast_to(allowed, (6, n, n)))
    assert st.report["w2_squared"] == s.report["w2_squared"]
    with pytest.raises(monge.InputError, match="allowed: mask is"):
        monge.spacetime(a, b, frames=6, allowed=np.ones((3, 3)))
    with pytest.raises(monge.InputError, match="evolving"):
        monge.spacetime(a, b, frames=6, method="bb", required=allowed)
