"""Sweeps from Python: the table equals the CLI's byte for byte, in chunks, from shards, on a
real Dask LocalCluster with two worker processes; bad input is a named error."""

import pathlib
import pickle
import shutil
import subprocess

import pytest

import hri_impedance as hri

ROOT = pathlib.Path(__file__).resolve().parents[3]

# A small grid with draws: 2 grid points x 3 draws of 0.3 s.
GRID = ["inner.k1=5,10"]
VARY = ["inner.kappa_e_m=0.8:0.9", "outer.mode.eta=0.1:0.9"]
CLI = [
    "--grid", GRID[0], "--vary", VARY[0], "--vary", VARY[1],
    "--n", "3", "--t-final", "0.3", "--seed", "5",
]


def small():
    return hri.Sweep(grid=GRID, vary=VARY, n=3, seed=5, t_final_s=0.3)


@pytest.fixture(scope="module")
def cli_table(tmp_path_factory):
    """The table of `cargo xtask sweep` for the same sweep (the project's CLI, built by cargo)."""
    if shutil.which("cargo") is None:
        pytest.skip("cargo is not on PATH: the CLI comparison needs the project's checkout")
    out = tmp_path_factory.mktemp("cli") / "sweep.csv"
    subprocess.run(
        ["cargo", "xtask", "sweep", *CLI, "--out", str(out)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    return out.read_text()


def test_the_table_is_the_clis_byte_for_byte(cli_table):
    s = small()
    assert len(s) == 6
    assert s.table() == cli_table
    assert s.table(threads=1) == cli_table
    # Any split into ranges gives the same rows.
    rows = "".join(s.rows(a, min(a + 4, 6)) for a in range(0, 6, 4))
    assert s.header() + rows == cli_table
    assert s.columns == cli_table.splitlines()[0].split(",")


def test_python_shards_merge_with_the_cli_into_the_table(cli_table, tmp_path):
    s = small()
    for i in range(4):
        (tmp_path / f"sweep.shard-{i}-of-4.csv").write_text(s.shard(i, 4))
    assert s.hash in s.shard(0, 4).splitlines()[0]
    subprocess.run(
        ["cargo", "xtask", "sweep", "merge", str(tmp_path)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    assert (tmp_path / "sweep.csv").read_text() == cli_table


def test_a_variant_depends_on_its_index_alone():
    s = small()
    more = hri.Sweep(grid=GRID, vary=VARY, n=300, seed=5, t_final_s=0.3)
    assert more.hash != s.hash
    # Variant 2 is the third draw of the first grid point in both.
    assert more.variant(2).to_toml() == s.variant(2).to_toml()
    assert more.rows(2, 3).split(",")[3:] == s.rows(2, 3).split(",")[3:]


def test_a_sweep_pickles_as_its_arguments():
    s = small()
    t = pickle.loads(pickle.dumps(s))
    assert (t.hash, len(t)) == (s.hash, len(s))
    base = hri.Scenario.paper("fixed")
    b = hri.Sweep(base, grid=["inner.ks=100,300"])
    assert pickle.loads(pickle.dumps(b)).hash == b.hash
    assert pickle.loads(pickle.dumps(base)).to_toml() == base.to_toml()


def test_bad_input_is_a_named_error():
    for kwargs, want in [
        (dict(vary=["inner.kappa_e_m=2:1"]), "LO must not exceed HI"),
        (dict(grid=["inner.nosuch=1,2"]), "inner.nosuch"),
        (dict(vary=["inner.kappa_e_m=1:2"], grid=["inner.kappa_e_m=1,2"]), "given twice"),
        (dict(set=["inner.kappa_e_m"]), "PATH=VALUE"),
        (dict(n=0), "at least one variant"),
    ]:
        with pytest.raises(hri.ConfigError, match=want):
            hri.Sweep(**kwargs)
    with pytest.raises(hri.ConfigError, match="without --vary or --grid"):
        hri.Sweep(hri.Scenario.paper("fixed"))
    s = small()
    with pytest.raises(IndexError, match="the sweep has 6 variants"):
        s.rows(4, 7)
    with pytest.raises(IndexError, match="variant 6"):
        s.variant(6)
    with pytest.raises(hri.ConfigError, match="--shard 4/4"):
        s.shard(4, 4)
    with pytest.raises(hri.ConfigError, match="threads = 0"):
        s.table(threads=0)


def test_a_dask_local_cluster_with_two_processes_gives_the_clis_table(cli_table, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    from hri_impedance.dask import chunks, run_sweep

    assert chunks(5, 2) == [(0, 2), (2, 4), (4, 5)]
    s = small()
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert len(client.nthreads()) == 2
        assert run_sweep(client, s, chunk=2) == cli_table
        out = tmp_path / "sweep.csv"
        assert run_sweep(client, s, path=out) is None
        assert out.read_text() == cli_table
        assert [p.name for p in tmp_path.iterdir()] == ["sweep.csv"]


def test_the_stubs_cover_every_exported_name():
    import ast

    # The installed package ships its stubs and the py.typed marker.
    stubs = pathlib.Path(hri.__file__).with_name("__init__.pyi")
    tree = ast.parse(stubs.read_text())
    declared = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            declared.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            declared.add(node.target.id)
    missing = sorted(set(hri.__all__) - declared)
    assert not missing, f"exported but not in the stubs: {missing}"
    assert stubs.with_name("py.typed").exists()
