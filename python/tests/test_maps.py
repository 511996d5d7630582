"""Ball and sphere maps: the CLI's reports and image meshes on the same input, and what the maps promise."""
import os

import numpy as np
import pytest

import monge
from conftest import ROOT

ICO = os.path.join(ROOT, "data", "surfaces", "icosphere_162.obj")
ELL = os.path.join(ROOT, "data", "surfaces", "ellipsoid_642.obj")


def grid_ball(k=5):
    g = np.linspace(-1, 1, k)
    pts = np.array([[x, y, z] for x in g for y in g for z in g])
    return monge.Mesh(np.ascontiguousarray(pts), tets=np.ascontiguousarray(monge.triangulate(pts)))


def test_ball_map_against_cli(cli, tmp_path):
    mesh = grid_ball()
    path = tmp_path / "cube.mesh"
    monge.write_mesh(path, mesh)
    r = cli("ball", "--mesh", path, "--out", tmp_path / "out", "--force")
    m = monge.ball_map(mesh)
    image = monge.read_mesh(tmp_path / "out" / "ball.mesh")
    assert np.array_equal(image.vertices, m.vertices) and np.array_equal(image.tets, m.mesh.tets)
    for k in ("energy", "transport_cost", "stretch_std", "folded_tets", "removed_tets", "n_tets", "iterations"):
        assert m.report[k] == r[k], k
    assert set(m.report) == set(r)


def test_ball_map_properties():
    m = monge.ball_map(grid_ball(), method="vomt")
    assert np.linalg.norm(m.vertices, axis=1).max() <= 1 + 1e-9
    assert m.report["method"] == "vomt" and m.report["folded_tets"] == 0
    assert m.stretch.shape == (len(m.mesh.tets),)
    with pytest.raises(monge.InputError, match="tetrahedral"):
        monge.ball_map(monge.read_mesh(ICO))
    with pytest.raises(monge.InputError, match="method"):
        monge.ball_map(grid_ball(), method="sem")


def test_ball_map_unfolds_like_the_cli(cli):
    spot = os.path.join(ROOT, "data", "tets", "spot_18k.node")
    mesh = monge.read_mesh(spot)
    m, raw = monge.ball_map(mesh), monge.ball_map(mesh, unfold=False)
    assert m.report["folded_tets_raw"] == raw.report["folded_tets"] > 50
    assert m.report["folded_tets"] == 0 and m.report["unfold"]["folded_after"] == 0 and raw.report["unfold"] is None
    r = cli("ball", "--mesh", spot)
    assert m.report["folded_tets"] == r["folded_tets"] and m.report["stretch_std"] == r["stretch_std"]
    assert cli("ball", "--mesh", spot, "--no-unfold")["folded_tets"] == raw.report["folded_tets"]


def test_sphere_map_unfolds_like_the_cli(cli):
    spot = os.path.join(ROOT, "data", "surfaces", "spot.obj")
    mesh = monge.read_mesh(spot)
    m, raw = monge.sphere_map(mesh, method="aomt"), monge.sphere_map(mesh, method="aomt", unfold=False)
    assert m.report["folded_triangles_raw"] == raw.report["folded_triangles"] > 5
    assert m.report["folded_triangles"] == 0 and m.report["unfold"]["folded_after"] == 0 and raw.report["unfold"] is None
    assert np.allclose(np.linalg.norm(m.vertices, axis=1), 1)
    r = cli("sphere", "--mesh", spot, "--method", "aomt")
    assert m.report["folded_triangles"] == r["folded_triangles"] and m.report["stretch_std"] == r["stretch_std"]
    assert cli("sphere", "--mesh", spot, "--method", "aomt", "--no-unfold")["folded_triangles"] == raw.report[
        "folded_triangles"]


@pytest.mark.parametrize("method", ["sem", "aomt"])
def test_sphere_map_against_cli(cli, tmp_path, method):
    r = cli("sphere", "--mesh", ELL, "--method", method, "--out", tmp_path / "out", "--force")
    m = monge.sphere_map(monge.read_mesh(ELL), method=method)
    image = monge.read_mesh(tmp_path / "out" / "sphere.ply")
    assert np.array_equal(image.vertices, m.vertices) and np.array_equal(image.triangles, m.mesh.triangles)
    for k in ("energy", "transport_cost", "stretch_std", "folded_triangles", "iterations"):
        assert m.report[k] == r[k], k
    assert set(m.report) == set(r)


def test_sphere_map_properties():
    m = monge.sphere_map(monge.read_mesh(ELL))
    assert np.allclose(np.linalg.norm(m.vertices, axis=1), 1, atol=1e-12)
    assert m.report["folded_triangles"] == 0 and abs(m.report["stretch_mean"] - 1) < 1e-3  # area-preserving
    # A tet mesh maps its boundary surface.
    b = monge.sphere_map(grid_ball())
    assert b.mesh.triangles is not None and b.report["n_triangles"] == len(b.mesh.triangles)


def test_ball_and_sphere_map_progress():
    # Each history entry reaches the callable as it is made, the same dicts as report["history"], in order; the
    # result is the one without a callable.
    logs = []
    m = monge.ball_map(grid_ball(), method="vomt", progress=logs.append)
    assert logs == m.report["history"] and len(logs) >= 3
    assert m.report["energy"] == monge.ball_map(grid_ball(), method="vomt").report["energy"]
    logs = []
    s = monge.sphere_map(monge.read_mesh(ELL), method="aomt", progress=logs.append)
    assert logs == s.report["history"] and logs[0]["stage"] == "linear"
    stages = [e["stage"] for e in logs]
    assert stages.index("aomt") > stages.index("sem")

    def boom(entry):
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError, match="stop"):
        monge.sphere_map(monge.read_mesh(ELL), progress=boom)
    with pytest.raises(RuntimeError, match="stop"):
        monge.ball_map(grid_ball(), progress=boom)
