"""Every malformed-input case raises ParseError with the right path, line, column and expectation."""
import pytest

import bezcore
from bezcore import ParseError

PATCH = "4 1\n0 0 0\n1 0 0\n0 1 0\n1 1 1\n"


def parse_error(text, **kw):
    with pytest.raises(ParseError) as info:
        bezcore.loads(text, path="bad.bv", **kw)
    e = info.value
    assert isinstance(e, bezcore.BezcoreError)
    assert e.path == "bad.bv" and str(e).startswith(f"bad.bv:{e.line}:{e.column}: expected")
    return e


@pytest.mark.parametrize("text, line, column, expected", [
    ("7\n1 2 3\n", 1, 1, "patch kind"),
    (PATCH + "\n  x 1\n", 7, 3, "patch kind"),
    ("4 1\n0 0 0\n1 0 zero\n", 3, 5, "coordinate z of control point of patch 1, point 1 (a number)"),
    ("4 1\n0 0 nan\n", 2, 5, "finite"),
    ("4 1\n0 0 0\ninf 0 0\n", 3, 1, "finite"),
    ("4 1\n0 0 0\n1e999 0 0\n", 3, 1, "float64 range"),
    ("4 0\n", 1, 3, "degree of patch 1 in [1, 64]"),
    ("5 2 65\n", 1, 5, "v degree of patch 1 in [1, 64]"),
    ("4 1.5\n", 1, 3, "an integer"),
    ("4 1\n0 0 0\n1 0 0\n", 4, 1, "coordinate x of control point of patch 1, point 2"),
    ("1\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", 6, 7, "vertex index of face 0 of patch 1 in [0, 2]"),
    ("1\n3 1\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", 6, 1, "at least 3"),
    ("1\n3 2\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 7, 1, "vertex count of face 1"),
    ("1\n-3 1\n", 2, 1, "vertex count of patch 1"),
    ("", 1, 1, "at least one patch"),
    ("group 2\n", 2, 1, "group name"),
    ("group 2 body #x\n" + PATCH, 1, 14, "'#<subdivision level>'"),
    ("group red body\n" + PATCH, 1, 7, "group colour index"),
    ("8 1 1\n0 0 0 1\n1 0 0 1\n0 1 0 1\n1 1 1\n", 6, 1, "coordinate w"),
    ("9 2 1\n" + "0 0 0\n" * 6 + "0 0 1\n" * 2, 10, 1, "normal coefficient"),
])
def test_bad_bv(text, line, column, expected):
    e = parse_error(text)
    assert (e.line, e.column) == (line, column), str(e)
    assert expected in e.expected, str(e)


def test_columns_count_characters_and_the_found_text_keeps_utf8(tmp_path):
    """A name with an accented letter (two bytes in UTF-8) before the error moves the column by
    one character, not two; the found token shows well-formed UTF-8 as it is and stray bytes
    (Latin-1 in a UTF-8 message) as '?'."""
    e = parse_error("group 2 B\u00e9zier #x\n" + PATCH)
    assert (e.line, e.column) == (1, 16), str(e)
    e = parse_error("4 1\n0 0 0\n1 0 \u00e9t\u00e9\n")
    assert (e.line, e.column) == (3, 5) and e.found == "'\u00e9t\u00e9'", str(e)
    f = tmp_path / "latin1.bv"
    f.write_bytes(b"4 1\n0 0 0\n1 0 \xe9t\xe9\n")
    with pytest.raises(ParseError) as info:
        bezcore.load(f)
    assert info.value.found == "'?t?'" and info.value.column == 5
    e = parse_error("4 1\n0 0 0\n1 0 " + "\u00fc" * 50 + "\n")
    assert e.found == "'" + "\u00fc" * 40 + "...'"
    # each stray byte (Latin-1 copyright, degree, plus-minus; an overlong NUL) is one column and
    # one '?'; a C1 control (U+0085, a line break to Python) shows as '?'
    for raw, column, found in ((b"group 2 \xa9\xb0\xb1 #x\n", 13, "'#x'"), (b"group 2 \xe0\x80\x80 #x\n", 13, "'#x'"),
                               (b"4 1\n0 0 \xa9\xb0\n", 5, "'??'"), (b"4 1\n0 0 a\xc2\x85b\n", 5, "'a?b'")):
        f.write_bytes(raw + PATCH.encode())
        with pytest.raises(ParseError) as info:
            bezcore.load(f)
        assert (info.value.column, info.value.found) == (column, found), (raw, str(info.value))
        assert len(str(info.value).splitlines()) == 1


def test_degree_limit_is_configurable():
    e = parse_error("4 6\n", max_degree=5)
    assert "in [1, 5]" in e.expected
    assert len(bezcore.loads("4 6\n" + "0 0 0\n" * 49, max_degree=6)) == 1


def test_memory_budget():
    # a count far beyond what the file holds is refused before any allocation, at the count
    e = parse_error("1\n2000000000 1\n0 0 0\n")
    assert (e.line, e.column) == (2, 1) and "memory budget" in e.expected and "vertices" in e.expected
    e = parse_error("1\n3 2000000000\n0 0 0\n")
    assert (e.line, e.column) == (2, 3) and "memory budget" in e.expected and "faces" in e.expected
    e = parse_error("1\n3 1\n0 0 0 1 0 0 0 1 0\n2000000000 0 1 2\n")
    assert (e.line, e.column) == (4, 1) and "memory budget" in e.expected
    e = parse_error("OFF\n2000000000 1 0\n", format="off")
    assert (e.line, e.column) == (2, 1) and "memory budget" in e.expected
    e = parse_error("1\n2000 1\n0 0 0\n")  # within budget: fails where the file ends
    assert (e.line, e.column) == (4, 1) and "coordinate x of vertex of patch 1, 1" in e.expected
    e = parse_error(PATCH * 3, max_values=20)
    assert "memory budget" in e.expected and e.line == 7


def test_file_size_budget(tmp_path):
    f = tmp_path / "big.bv"
    f.write_text(PATCH * 10)
    with pytest.raises(ParseError) as info:
        bezcore.load(f, max_file_bytes=50)
    assert "at most 50 bytes" in info.value.expected and info.value.path == str(f)


def test_missing_file_and_unknown_extension(tmp_path):
    with pytest.raises(ParseError) as info:
        bezcore.load(tmp_path / "none.bv")
    assert "readable" in info.value.expected
    f = tmp_path / "scene.xyz"
    f.write_text(PATCH)
    with pytest.raises(ParseError) as info:
        bezcore.load(f)
    assert ".bv, .obj or .off" in info.value.expected


def test_bad_obj_and_off():
    with pytest.raises(ParseError) as info:
        bezcore.loads("v 0 0 0\nv 1 0 0\nf 1 2 3\n", format="obj", path="m.obj")
    assert (info.value.line, info.value.column) == (3, 7)
    with pytest.raises(ParseError) as info:
        bezcore.loads("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", format="obj", path="m.obj")
    assert info.value.line == 4 and "at least 3" in info.value.expected
    with pytest.raises(ParseError) as info:
        bezcore.loads("OFF\n3 1 0\n0 0 0\n1 0 0\n", format="off", path="m.off")
    assert info.value.line == 5 and "coordinate x of vertex 2" in info.value.expected
    # Geomview's keyword is optional: a file may start with its counts, then needs its vertices
    with pytest.raises(ParseError) as info:
        bezcore.loads("3 1 0\n", format="off", path="m.off")
    assert info.value.line == 2 and "coordinate x of vertex 0" in info.value.expected
    with pytest.raises(ParseError) as info:
        bezcore.loads("OF 3 1 0\n", format="off", path="m.off")
    assert (info.value.line, info.value.column) == (1, 1) and "'OFF' or the counts" in info.value.expected


def test_no_partial_scene():
    # a good patch followed by a bad one: nothing is returned
    with pytest.raises(ParseError):
        bezcore.loads(PATCH + "4 1\n0 0 0\n")


def test_the_loaders_limits_are_checked():
    """max_degree=2.5 failed in the core with the whole scene text in its message, and True was
    taken as 1; loads takes str or bytes (a file's bytes: Latin-1 group names too)."""
    text = open(bezcore.examples.path("teapot")).read()
    for kw, err, message in ((dict(max_degree=2.5), TypeError, "max_degree must be an integer, got 2.5"),
                             (dict(max_degree=True), TypeError, "max_degree must be an integer, got True"),
                             (dict(max_values=1e6), TypeError, "max_values must be an integer"),
                             (dict(max_file_bytes=None), TypeError, "max_file_bytes must be an integer, got None"),
                             (dict(max_degree=65), ValueError, "max_degree must be between 1 and 64")):
        with pytest.raises(err, match=message) as e:
            bezcore.loads(text, **kw)
        assert len(str(e.value)) < 200
        with pytest.raises(err, match=message):
            bezcore.load(bezcore.examples.path("teapot"), **kw)
    with pytest.raises(TypeError, match="loads takes the scene as a str or bytes, got NoneType"):
        bezcore.loads(None)
    with pytest.raises(TypeError, match="format must be 'bv', 'obj', 'off' or None, got 3"):
        bezcore.load(bezcore.examples.path("teapot"), format=3)
    for data in (text.encode(), bytearray(text.encode()), memoryview(text.encode())):
        assert bezcore.loads(data).buckets[0].points.tobytes() == bezcore.loads(text).buckets[0].points.tobytes()
    assert bezcore.loads(b"group 1 caf\xe9\n1 3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").groups[0].name == "caf\xe9"
