"""granet.interop.csv and ``granet import --format csv``: tables in, validated packings out."""

import networkx as nx
import pytest

from granet.cli import main
from granet.interop.csv import read_csv_packing
from granet.io import GranetFileError, load_packing
from granet.network import analyze_packing, threshold_graph

PARTICLES = """id,x,y,radius,wall
10,0.0,0.0,0.5,0
20,1.0,0.0,0.5,0
30,0.5,0.866,0.5,0
40,2.0,0.0,0.5,1
"""
CONTACTS = """i,j,normal_force,tangential_force
10,20,1.0,0.1
30,10,2.0,-0.1
20,30,3.0,0.0
20,40,4.0,0.0
"""


def write(tmp_path, particles=PARTICLES, contacts=CONTACTS):
    p, c = tmp_path / "P.csv", tmp_path / "C.csv"
    p.write_text(particles)
    c.write_text(contacts)
    return p, c


def test_csv_tables_become_a_packing_with_ids_mapped(tmp_path):
    ds = read_csv_packing(*write(tmp_path))
    assert ds["particle_id"].values.tolist() == [10, 20, 30, 40]
    pairs = sorted(
        zip(ds["contact_i"].values.tolist(), ds["contact_j"].values.tolist(), strict=True)
    )
    assert pairs == [(0, 1), (0, 2), (1, 2), (1, 3)]
    assert ds["wall"].values.tolist() == [0, 0, 0, 1]
    graph = threshold_graph(ds, 0.0)  # the wall grain 3 and its contact are not in the network
    assert sorted(graph.edges) == [(0, 1), (0, 2), (1, 2)]
    assert graph.graph["mean_force"] == 2.0


def test_csv_import_cli_writes_a_packing_the_analysis_reads(tmp_path):
    p, c = write(
        tmp_path,
        PARTICLES.replace(",wall", "").replace(",0\n", "\n").replace(",1\n", "\n"),
        "i,j,normal_force\n10,20,1\n30,10,2\n20,30,3\n",
    )
    out = tmp_path / "packing.nc"
    assert (
        main(
            [
                "import",
                "--format",
                "csv",
                "--particles",
                str(p),
                "--contacts",
                str(c),
                "-o",
                str(out),
            ]
        )
        == 0
    )
    packing = load_packing(out)
    assert "tangential_force" not in packing and "overlap" not in packing
    metrics = analyze_packing(out, [0.0, 1.0])
    # <F> = 2: at f = 1 only the contact with F = 3 is an edge (two nodes of degree 1)
    assert metrics["mean_degree"].values.tolist() == [2.0, 1.0]
    assert metrics["edge_count"].values.tolist() == [3, 1]


def test_csv_import_with_a_periodic_box(tmp_path):
    particles = "id,x,y,radius\n1,0.5,3.0,0.5\n2,5.5,3.0,0.5\n3,2.5,3.0,0.5\n"
    p, c = write(tmp_path, particles, "i,j,normal_force\n1,2,1.0\n")
    out = tmp_path / "packing.nc"
    argv = [
        "import",
        "--format",
        "csv",
        "--particles",
        str(p),
        "--contacts",
        str(c),
        "-o",
        str(out),
        "--box",
        "0",
        "6",
        "0",
        "6",
        "--periodic",
    ]
    assert main(argv) == 0
    assert load_packing(out)["periodic_box"].values.tolist() == [0, 6, 0, 6]
    graph = threshold_graph(out, 0.0)
    assert list(graph.edges) == [(0, 1)]  # the contact across the boundary is an edge


@pytest.mark.parametrize(
    "particles, contacts, message",
    [
        (PARTICLES.replace("radius", "r"), CONTACTS, r"P.csv: missing column\(s\) radius"),
        (PARTICLES, CONTACTS.replace("normal_force", "fn"), r"C.csv: missing column\(s\) normal"),
        (
            PARTICLES,
            CONTACTS.replace("30,10", "30,99"),
            r"C.csv: line 3, column 'j': particle id 99",
        ),
        (
            PARTICLES,
            CONTACTS + "20,10,5,0\n",
            r"C.csv: lines 2 and 6: the pair of particles \(10, 20\)",
        ),
        (
            PARTICLES,
            CONTACTS.replace("2.0,-0.1", "nan,-0.1"),
            r"C.csv: line 3, column 'normal_force'.*NaN",
        ),
        (PARTICLES.replace("0.866", "NaN"), CONTACTS, r"P.csv: line 4, column 'y'.*NaN"),
        (
            PARTICLES.replace("0.866", "abc"),
            CONTACTS,
            r"P.csv: line 4, column 'y': 'abc' is not a number",
        ),
        (
            PARTICLES.replace("30,", "20,"),
            CONTACTS,
            r"P.csv: lines 3 and 4: particle id 20 listed twice",
        ),
        (
            PARTICLES,
            CONTACTS.replace("20,30,3.0", "30,30,3.0"),
            r"C.csv: line 4: contact of particle 30 with itself",
        ),
        (
            PARTICLES,
            CONTACTS.replace("2.0,-0.1", "-2.0,-0.1"),
            r"C.csv: line 3, column 'normal_force': negative",
        ),
        (PARTICLES.replace("0.5,1\n", "0.5,2\n"), CONTACTS, r"P.csv: line 5, column 'wall'"),
        (
            PARTICLES.replace("1.0,0.0,0.5,0", "1.0,0.0"),
            CONTACTS,
            r"P.csv: line 3: 3 fields, the header has 5",
        ),
        (
            PARTICLES,
            CONTACTS.replace("10,20", "10.5,20"),
            r"C.csv: line 2, column 'i': 10.5 is not an integer",
        ),
    ],
)
def test_bad_csv_files_are_refused_naming_file_and_line(tmp_path, particles, contacts, message):
    p, c = write(tmp_path, particles, contacts)
    with pytest.raises(GranetFileError, match=message):
        read_csv_packing(p, c)


def test_cli_refusal_is_one_line_and_writes_nothing(tmp_path, capsys):
    p, c = write(tmp_path, PARTICLES, CONTACTS.replace("30,10", "30,99"))
    out = tmp_path / "packing.nc"
    argv = [
        "import",
        "--format",
        "csv",
        "--particles",
        str(p),
        "--contacts",
        str(c),
        "-o",
        str(out),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "C.csv: line 3" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    assert main([*argv, "--periodic"]) == 2
    assert "--periodic needs --box" in capsys.readouterr().err


def test_export_graphml_is_read_back_by_networkx(tmp_path):
    p, c = write(tmp_path)
    packing = tmp_path / "packing.nc"
    assert (
        main(
            [
                "import",
                "--format",
                "csv",
                "--particles",
                str(p),
                "--contacts",
                str(c),
                "-o",
                str(packing),
            ]
        )
        == 0
    )
    out = tmp_path / "g.graphml"
    assert main(["export", str(packing), "--graphml", str(out), "--threshold", "1"]) == 0
    back = nx.read_graphml(out, node_type=int)
    # <F> = 2 over the three bulk contacts: F > 2 keeps the contact 20-30 (F = 3) only
    assert sorted(back.edges) == [(1, 2)]
    assert back.edges[1, 2]["normal_force"] == 3.0
    assert back.nodes[2]["x"] == 0.5 and back.nodes[2]["y"] == 0.866
    assert back.nodes[2]["radius"] == 0.5 and back.nodes[2]["wall"] == 0
