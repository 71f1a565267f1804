"""A study file is read, expanded and checked against the FMU's model description before
anything runs, and its points fall into the groups of one FMU instance each: no FMU, no
cluster (the model description of python/tests/data; the dressings of
data/validation_cases.csv)."""

import pathlib

import pytest

from grinding_contact.sweep.study import StudyError, fmu_variables, groups_of, load_study, read_points

DESCRIPTION = pathlib.Path(__file__).parent / "data" / "modelDescription.xml"


def study(tmp_path, text, name="study.toml"):
    path = tmp_path / name
    path.write_text(text)
    return load_study(path, DESCRIPTION)[1]


def test_a_grid_is_every_combination_then_the_explicit_points_each_with_the_fixed_values(tmp_path):
    points = study(tmp_path, """
[fixed]
nWheels = 2
seed = 7
[grid]
seed = [1, 2]
Fn = [4e3, 8e3]
[[points]]
Fn = 9.3e3
""")
    assert [p["values"] for p in points] == [
        {"nWheels": 2, "seed": 1, "Fn": 4e3}, {"nWheels": 2, "seed": 1, "Fn": 8e3},
        {"nWheels": 2, "seed": 2, "Fn": 4e3}, {"nWheels": 2, "seed": 2, "Fn": 8e3},
        {"nWheels": 2, "seed": 7, "Fn": 9.3e3}]
    assert [p["point"] for p in points] == [1, 2, 3, 4, 5]
    assert points[4]["label"] == "study.toml point 5"


def test_a_csv_study_is_one_point_per_row_and_an_empty_cell_keeps_the_fmus_default(tmp_path):
    points = study(tmp_path, "wheel,seed,Fn\nA46I8V,1,9.3e3\nA60K7V,,16.4e3\n", name="points.csv")
    assert [p["values"] for p in points] == [{"wheel": "A46I8V", "seed": 1, "Fn": 9.3e3},
                                             {"wheel": "A60K7V", "Fn": 16.4e3}]
    assert points[1]["label"] == "points.csv row 3"


def test_the_dressing_shorthand_sets_the_papers_dresser_settings_exactly_as_written(tmp_path):
    coarse, medium, fine = study(tmp_path, "[grid]\ndressing = ['coarse', 'M', 'fine']\n")
    assert medium["own"] == {"dressing": "M"}
    assert medium["values"] == {"a_d": 20e-6, "f_d": 0.4e-3, "u_d": 2.0}
    assert (coarse["values"]["f_d"], coarse["values"]["u_d"]) == (0.8e-3, 1.0)
    assert (fine["values"]["f_d"], fine["values"]["u_d"]) == (0.2e-3, 4.0)


def test_mu_sets_the_tangential_force_from_the_points_or_the_fmus_normal_force(tmp_path):
    given, default = study(tmp_path, "[[points]]\nmu = 0.5\nFn = 16.4e3\n[[points]]\nmu = 0.5\n")
    assert given["values"]["Ft"] == 0.5 * 16.4e3 and given["own"] == {"mu": 0.5}
    assert default["values"] == {"Ft": 0.5 * 9300.0}


def test_values_take_the_fmus_types_enumeration_items_included(tmp_path):
    (point,) = study(tmp_path, "[[points]]\nnWheels = '3'\nsolver = 'explicit'\nresponseMode = 'map'\n"
                               "useMachineStiffness = 'true'\ntolerance = '1e-4'\n")
    assert point["values"] == {"nWheels": 3, "solver": 2, "responseMode": 2, "useMachineStiffness": True,
                               "tolerance": 1e-4}


BAD_STUDIES = [
    # (study text, words the refusal must contain)
    ("[grid]\nFnn = 9.3e3\n", ["'Fnn'", "did you mean Fn"]),
    ("[grid]\nnWheels = [1, 0]\n", ["point 2", "nWheels = 0", "1 <= nWheels <= 64"]),
    ("[grid]\ntolerance = 2.0\n", ["tolerance = 2.0", "1e-12 <= tolerance <= 1"]),
    ("[grid]\ntolerance = 0.0\n", ["tolerance = 0.0", "1e-12 <= tolerance <= 1"]),
    ("[grid]\nFn = -1.0\n", ["Fn = -1.0", "0 <= Fn <= 1e7", "[N/m]"]),
    ("[grid]\nFn = inf\n", ["Fn = inf", "0 <= Fn <= 1e7"]),
    ("[grid]\nseed = 1.5\n", ["seed = 1.5", "Integer"]),
    ("[grid]\nseed = true\n", ["seed = True", "not a Boolean"]),
    ("[grid]\nlc = 1e-3\n", ["lc is an output"]),
    ("[grid]\nsolver = 'implicit'\n", ["solver = 'implicit'", "static (1), explicit (2)"]),
    ("[grid]\nresponseMode = 3\n", ["responseMode = 3", "exact (1), map (2)"]),
    ("[grid]\nuseMachineStiffness = 'yes'\n", ["a Boolean, allowed true or false"]),
    ("[grid]\nwheel = 46\n", ["wheel = 46", "a String"]),
    ("[grid]\ndressing = 'X'\n", ["dressing = 'X'", "C, M, F"]),
    ("[grid]\nmu = -0.1\n", ["mu = -0.1", "mu >= 0"]),
    ("[grid]\nmu = 0.5\nFt = 1e3\n", ["both mu and Ft"]),
    ("[grid]\ndressing = 'C'\nf_d = 1e-4\n", ["also gives f_d"]),
    ("[[points]]\nFn = 1e3\n[[points]]\nFn = 1e3\n", ["point 2 repeats", "point 1"]),
    ("[grids]\nFn = 1e3\n", ["unknown section(s) grids"]),
    ("[grid]\nFn = []\n", ["a grid axis needs at least one value"]),
    ("[fixed]\nFn = 1e3\n", ["no points"]),
    ("[grid\n", ["not valid TOML"]),
]


@pytest.mark.parametrize("text,words", BAD_STUDIES, ids=[w[0] for _, w in BAD_STUDIES])
def test_a_bad_study_is_refused_naming_the_point_the_variable_and_what_is_allowed(text, words, tmp_path):
    with pytest.raises(StudyError) as refusal:
        study(tmp_path, text)
    for w in words:
        assert w in str(refusal.value), str(refusal.value)


def test_a_study_file_is_toml_or_csv(tmp_path):
    other = tmp_path / "study.json"
    other.write_text("{}")
    with pytest.raises(StudyError, match=r"a study file is \.toml or \.csv"):
        read_points(other)
    with pytest.raises(StudyError, match="no such study file"):
        read_points(tmp_path / "missing.toml")


def test_the_points_that_share_every_parameter_are_one_group_in_order_of_first_appearance(tmp_path):
    points = study(tmp_path, "[grid]\nseed = [1, 2]\nFn = [4e3, 8e3]\na = [1e-5, 2e-5]\n")
    variables = fmu_variables(DESCRIPTION)
    groups = groups_of(points, variables)
    assert [params for params, _ in groups] == [{"seed": 1}, {"seed": 2}]
    assert [[p["point"] for p in members] for _, members in groups] == [[1, 2, 3, 4], [5, 6, 7, 8]]


def test_a_points_key_is_its_fmu_values_whatever_their_order_or_shorthand(tmp_path):
    (shorthand,) = study(tmp_path, "[[points]]\ndressing = 'M'\nFn = 9.3e3\n")
    (by_hand,) = study(tmp_path, "[[points]]\nFn = 9.3e3\nu_d = 2.0\nf_d = 0.4e-3\na_d = 20e-6\n")
    assert shorthand["values"] == by_hand["values"] and shorthand["key"] == by_hand["key"]
