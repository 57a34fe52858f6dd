"""Hostile and broken URDF documents: each is a clear ``ValueError`` and nothing is read or written.

The hostile cases are the classic XML attacks: an external entity naming a local file (its
content must appear nowhere), a parameter entity, an external DTD, and the billion-laughs
entity-expansion bomb. The broken ones: truncated XML (the error names the line), a joint with
no limits, a cycle, a missing link, bad numbers, an unknown joint type, duplicate names.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from sympy.physics.vector import dynamicsymbols

from moro import Robot
from moro.adapters.urdf import (
    DEFAULT_MAX_BYTES,
    DEFAULT_MAX_ELEMENTS,
    check_mesh_path,
    mesh_files,
    parse_urdf,
)
from moro.errors import InvalidFileError, InvalidValueError
from moro.urdf import robot_from_urdf

Q1, Q2 = dynamicsymbols("q_1 q_2")

SECRET = "SECRET-4c1f-do-not-leak"

ARM = """<robot name="arm">
  <link name="base"/><link name="{link}"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""
TIP = ARM.format(link="tip")


@pytest.fixture
def secret_file(tmp_path):
    path = tmp_path / "secret.txt"
    path.write_text(SECRET)
    return path


@pytest.fixture
def quiet_directory(tmp_path, monkeypatch):
    """A working directory that must stay as it is (nothing written)."""
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    yield work
    assert list(work.iterdir()) == []


def _refused(document, match: str) -> ValueError:
    with pytest.raises(ValueError, match=match) as info:
        Robot.from_urdf(document)
    assert SECRET not in str(info.value)
    return info.value


@pytest.mark.usefixtures("quiet_directory")
@pytest.mark.parametrize("where", ["attribute", "text"])
def test_external_entity_naming_a_local_file_is_refused_and_never_read(secret_file, where):
    reference = "&xxe;"
    link = (
        f'<link name="{reference}"/>'
        if where == "attribute"
        else f'<link name="tip"><!-- -->{reference}</link>'
    )
    document = (
        f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY xxe SYSTEM "{secret_file.as_uri()}">]>\n'
        + ARM.replace('<link name="{link}"/>', link)
    )
    _refused(document, "entit")


def test_external_entity_in_a_file_source_is_refused(secret_file, tmp_path):
    path = tmp_path / "hostile.urdf"
    path.write_text(
        f'<!DOCTYPE robot [<!ENTITY xxe SYSTEM "{secret_file.as_uri()}">]>\n'
        + ARM.replace("{link}", "tip").replace('name="arm"', 'name="&xxe;"')
    )
    _refused(path, "entit")


def test_parameter_entity_and_external_dtd_are_refused(secret_file):
    _refused(
        f'<!DOCTYPE robot [<!ENTITY % p SYSTEM "{secret_file.as_uri()}"> %p;]>'
        + ARM.format(link="tip"),
        "declares the XML entities",
    )
    _refused(
        f'<!DOCTYPE robot SYSTEM "{secret_file.as_uri()}">' + ARM.format(link="tip"), "external DTD"
    )


def test_billion_laughs_is_refused_without_expansion():
    lols = "".join(
        f'<!ENTITY lol{k} "{"".join(f"&lol{k - 1};" for _ in range(10))}">' for k in range(1, 10)
    )
    document = (
        f'<!DOCTYPE robot [<!ENTITY lol0 "lol">{lols}]>'
        '<robot name="&lol9;"><link name="a"/></robot>'
    )
    error = _refused(document, "entity-expansion bomb")
    assert len(str(error)) < 600


def test_a_plain_doctype_without_entities_is_accepted():
    robot = Robot.from_urdf('<?xml version="1.0"?>\n<!DOCTYPE robot>\n' + ARM.format(link="tip"))
    assert robot.dof == 1


def test_xinclude_is_not_processed(secret_file):
    document = ARM.format(link="tip").replace(
        "<robot ",
        f'<robot xmlns:xi="http://www.w3.org/2001/XInclude"><xi:include href="{secret_file}"/><x ',
    )
    document = document.replace('<x name="arm">', "")
    assert Robot.from_urdf(document).dof == 1


@pytest.mark.usefixtures("quiet_directory")
@pytest.mark.parametrize(
    "document, match",
    [
        ('<robot name="x">\n<link name="a">\n<inertial>', "not well-formed XML: line 3"),
        ('<robot name="x">\n  <link name="a"/>\n  <link name="b">\n</robot>', "line 4"),
        ("", "not well-formed XML"),
        ("<robot><link name='a'/></rbot>", "line 1"),
        ("<rover/>", "must have a <robot> root element"),
        (TIP.replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', ""),
         r"line 3: joint 'j1' is revolute but has no <limit"),
        (ARM.format(link="other"), "names the child link 'tip', which is not a <link> of the URDF"),
        (TIP.replace("</robot>", '<joint name="back" type="fixed"><parent link="tip"/>'
                                        '<child link="base"/></joint></robot>'), "cycle"),
        (TIP.replace("</robot>", '<link name="c"/><joint name="k" type="fixed"><parent link="c"/>'
                             '<child link="tip"/></joint></robot>'),
         "child of both joint 'j1' and joint 'k'"),
        (TIP.replace('lower="-1"', 'lower="soft"'),
         r"line 4: <limit lower='soft'> must hold 1 numbers"),
        (TIP.replace('xyz="0 0 1"', 'xyz="0 1"'), "must hold 3 finite numbers"),
        (TIP.replace('xyz="0 0 1"', 'xyz="0 0 nan"'), "must hold 3 finite numbers"),
        (TIP.replace('lower="-1"', 'lower="2"'), "lower=2.0 > upper=1.0"),
        (TIP.replace('type="revolute"', 'type="ball"'), "has the type 'ball'"),
        (ARM.format(link="base"), "link 'base' is defined twice"),
        (TIP.replace('<link name="base"/>', "<link/>"), "a <link> has no name"),
        (TIP.replace('<parent link="base"/>', ""), "joint 'j1' needs <parent"),
        (TIP.replace('<link name="base"/>', '<link name="base"><inertial><mass value="-1"/>'
                                        "</inertial></link>"), "negative mass"),
    ],
)  # fmt: skip
def test_broken_documents_are_clear_errors(document, match):
    with pytest.raises(ValueError, match=match):
        Robot.from_urdf(document) if document else parse_urdf(b"", "URDF text")


def test_parse_names_its_source_in_errors():
    with pytest.raises(ValueError, match="my_arm.urdf is not well-formed XML: line 1"):
        parse_urdf(b"<robot", "my_arm.urdf")


def test_a_missing_link_in_a_file_names_the_file_and_line(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text(ARM.format(link="other"))
    with pytest.raises(
        ValueError, match=r"broken.urdf line 3: joint 'j1' names the child link 'tip'"
    ):
        Robot.from_urdf(path)


def test_a_failed_export_writes_nothing(tmp_path):
    from moro.abc import l1
    from moro.robots import planar_2r

    with pytest.raises(ValueError, match="no numerical value"):
        planar_2r(l1, 1).to_urdf(tmp_path / "arm.urdf")
    assert list(tmp_path.iterdir()) == []


def test_entities_in_a_utf16_document_are_refused_after_parsing(secret_file):
    """The byte scan cannot see UTF-16 declarations; the parsed DTD is checked as well."""
    document = (
        '<?xml version="1.0" encoding="UTF-16"?>\n'
        f'<!DOCTYPE robot [<!ENTITY xxe SYSTEM "{secret_file.as_uri()}">]>\n'
        + ARM.format(link="tip").replace('name="arm"', 'name="x"')
    ).encode("utf-16")
    _refused(document, "declares the XML entities")


def test_errors_are_moro_errors_naming_the_document():
    from moro.errors import InvalidValueError, UnsupportedRobotError

    with pytest.raises(InvalidValueError) as error:
        parse_urdf(b"<robot", "my_arm.urdf")
    assert error.value.argument == "my_arm.urdf" and error.value.value == "line 1"
    floating = ARM.format(link="tip").replace('type="revolute"', 'type="floating"')
    with pytest.raises(UnsupportedRobotError, match="floating") as error:
        Robot.from_urdf(floating)
    assert error.value.argument == "URDF text"


def test_engine_failures_are_engine_errors(monkeypatch):
    import yourdfpy
    from lxml import etree

    from moro.errors import EngineError
    from moro.robots import planar_2r

    def refuse(*args, **kwargs):
        raise etree.LxmlError("out of memory")

    monkeypatch.setattr(etree, "fromstring", refuse)
    with pytest.raises(EngineError, match="lxml: out of memory") as error:
        parse_urdf(ARM.format(link="tip"), "arm.urdf")
    assert isinstance(error.value.__cause__, etree.LxmlError)
    monkeypatch.undo()

    def broken(self):
        raise KeyError("tool0")

    monkeypatch.setattr(yourdfpy.URDF, "write_xml", broken)
    with pytest.raises(EngineError, match="yourdfpy could not write"):
        planar_2r().to_urdf()


# ---------------------------------------------------------------------- limits (B23)
def test_a_file_over_the_size_limit_is_refused_unread(tmp_path):
    path = tmp_path / "big.urdf"
    path.write_text(TIP + " " * 5000)
    size = path.stat().st_size
    with pytest.raises(InvalidFileError, match=rf"big.urdf has {size} bytes.*limit of 1000 bytes"):
        robot_from_urdf(path, max_bytes=1000)
    with pytest.raises(InvalidFileError, match="limit of 1000 bytes"):
        robot_from_urdf(path.read_text(), max_bytes=1000)  # text: its length
    assert robot_from_urdf(path, max_bytes=size).dof == 1


def test_a_document_over_the_element_limit_is_refused(tmp_path):
    links = "".join(f"<link name='extra{k}'/>" for k in range(50))
    path = tmp_path / "many.urdf"
    path.write_text(TIP.replace("</robot>", links + "</robot>"))
    with pytest.raises(InvalidFileError, match="more than 40 <link> and <joint> elements"):
        robot_from_urdf(path, max_elements=40, base_link="base")
    assert robot_from_urdf(path, max_elements=1000, base_link="base").dof == 1


def test_a_document_of_too_many_xml_elements_is_refused():
    """At most 20 XML elements per allowed link or joint: 3 allowed, 8 + 70 elements given."""
    document = TIP.replace("</robot>", "<extra/>" * 70 + "</robot>")
    with pytest.raises(InvalidFileError, match="more than 60 XML elements"):
        robot_from_urdf(document, max_elements=3)
    assert robot_from_urdf(document, max_elements=4).dof == 1


def test_limits_must_be_positive_integers():
    with pytest.raises(ValueError, match="max_bytes"):
        robot_from_urdf(TIP, max_bytes=0)
    with pytest.raises(TypeError, match="max_elements"):
        robot_from_urdf(TIP, max_elements=1.5)


def test_the_default_limits_are_documented():
    assert (DEFAULT_MAX_BYTES, DEFAULT_MAX_ELEMENTS) == (50_000_000, 100_000)
    assert "50,000,000" in robot_from_urdf.__doc__ and "100,000" in robot_from_urdf.__doc__


# ---------------------------------------------------------------------- poor cases
def test_a_negative_inertia_is_refused_naming_the_link():
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="-5" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
        "</inertial>"
    )
    document = TIP.replace('<link name="tip"/>', f'<link name="tip">{inertial}</link>')
    with pytest.raises(InvalidValueError, match="link 'tip' has an inertia no body can have"):
        Robot.from_urdf(document)


@pytest.mark.parametrize("document", [b"<robot/>", "<robot name='r'></robot>"])
def test_an_empty_document_says_it_has_no_links(document):
    with pytest.raises(InvalidValueError, match="has no <link> and no <joint> elements"):
        Robot.from_urdf(document)


def test_a_path_as_str_is_read_as_a_file(tmp_path, monkeypatch):
    (tmp_path / "x.urdf").write_text(TIP)
    assert Robot.from_urdf(str(tmp_path / "x.urdf")).joint_names == ["j1"]
    monkeypatch.chdir(tmp_path)
    assert Robot.from_urdf("x.urdf").joint_names == ["j1"]  # a suffix: a path
    (tmp_path / "plain").write_text(TIP)
    assert Robot.from_urdf("plain").joint_names == ["j1"]  # no arm of that name: a path
    with pytest.raises(InvalidFileError, match="missing.urdf: no such file"):
        Robot.from_urdf("missing.urdf")
    with pytest.raises(InvalidFileError, match="no such file"):
        Robot.from_urdf(tmp_path / "missing")


def test_an_arm_name_wins_over_a_file_of_that_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ur5").write_text(TIP)
    assert Robot.from_urdf("ur5").dof == 6  # the catalogue arm, not the 1-joint file
    assert Robot.from_urdf("./ur5").dof == 1  # a separator: the file
    assert Robot.from_urdf(Path("ur5")).dof == 1  # a Path: the file


@pytest.mark.parametrize("bad", ["a\x01b", "tab\there", "lone\ud800"])
def test_joint_names_xml_cannot_hold_are_refused_at_export(bad):
    robot = Robot((1.0, 0, 0, Q1), (1.0, 0, 0, Q2), joint_names=["ok", bad])
    with pytest.raises(InvalidValueError, match="joint 2 is named .*U\\+"):
        robot.to_urdf()


# ---------------------------------------------------------------------- generated names (B25)
def test_generated_names_never_take_a_user_joint_name():
    robot = Robot((1.0, 0, 0, Q1), (1.0, 0, 0, Q2), joint_names=["tool0_joint", "x"])
    text = robot.to_urdf()
    names = re.findall(r'<joint name="([^"]+)"', text)
    assert len(names) == len(set(names)) == 3 and names[:2] == ["tool0_joint", "x"]
    model = pin.buildModelFromXML(text)
    assert list(model.names)[1:] == ["tool0_joint", "x"]
    back = Robot.from_urdf(text)
    assert back.joint_names == ["tool0_joint", "x"]
    np.testing.assert_allclose(
        back.numeric().fk([0.3, -0.2]), robot.numeric().fk([0.3, -0.2]), atol=1e-12
    )


# ---------------------------------------------------------------------- mesh paths
MESH_ARM = """<robot name="m"><link name="base"><visual><geometry><mesh filename="{mesh}"/>
  </geometry></visual></link><link name="tip"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="tip"/></joint></robot>"""


@pytest.mark.parametrize("mesh", ["file:///etc/passwd", "/etc/passwd", "../outside.stl"])
def test_meshes_outside_the_allowed_folders_are_refused(tmp_path, mesh):
    (tmp_path / "outside.stl").write_text("solid")
    folder = tmp_path / "robot"
    folder.mkdir()
    urdf = folder / "m.urdf"
    urdf.write_text(MESH_ARM.format(mesh=mesh))
    with pytest.raises(InvalidFileError, match=f"the mesh '{re.escape(mesh)}' is the file"):
        mesh_files(urdf, [])
    assert len(mesh_files(urdf, [], allow_any=True)) == 1  # the explicit opt-in


def test_meshes_in_the_folder_and_packages_are_allowed(tmp_path):
    (tmp_path / "pkg" / "meshes").mkdir(parents=True)
    (tmp_path / "pkg" / "meshes" / "a.stl").write_text("solid")
    (tmp_path / "local.stl").write_text("solid")
    (tmp_path / "link.stl").symlink_to("/etc/passwd")
    for mesh, expected in [("local.stl", "local.stl"), ("package://pkg/meshes/a.stl", "a.stl")]:
        urdf = tmp_path / "m.urdf"
        urdf.write_text(MESH_ARM.format(mesh=mesh))
        assert [p.name for p in mesh_files(urdf, [tmp_path])] == [expected]
    for mesh in ["link.stl", "package://pkg/../../outside.stl", "package://nothing/a.stl"]:
        urdf.write_text(MESH_ARM.format(mesh=mesh))
        with pytest.raises(InvalidFileError, match=re.escape(repr(mesh))):
            mesh_files(urdf, [tmp_path])


def test_check_mesh_path(tmp_path):
    assert check_mesh_path(tmp_path / "a.stl", [tmp_path]) == (tmp_path / "a.stl").resolve()
    with pytest.raises(InvalidFileError, match="allow_any_mesh_path=True"):
        check_mesh_path("file:///etc/passwd", [tmp_path])
    assert check_mesh_path("file:///etc/passwd", [tmp_path], True) == Path("/etc/passwd")


# ---------------------------------------------------------------------- atomic writes (B26, B28)
WRITE_FAILS = """
import resource, signal
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
{code}
try:
    write({target!r})
except OSError as error:
    print("refused", error.errno)
"""

WRITERS = {
    "to_urdf": "from moro import robots\nwrite = robots.puma560().to_urdf",
    "RobotVisualizer.save": (
        "from moro import robots\nfrom moro.visualization import RobotVisualizer\n"
        "def write(path):\n    RobotVisualizer(robots.planar_2r()).save(path, [0.1, 0.2])"
    ),
    "MeshcatPage.save": (
        "from moro.visualization._meshcat import MeshcatPage\n"
        "write = MeshcatPage('<html>' + 'x' * 100_000 + '</html>', 800, 600).save"
    ),
}


@pytest.mark.skipif(sys.platform == "win32", reason="RLIMIT_FSIZE is POSIX")
@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_a_failing_write_leaves_the_old_file_intact(tmp_path, writer):
    target = tmp_path / ("old.urdf" if writer == "to_urdf" else "old.html")
    old = b"<old content/>\n" * 20
    target.write_bytes(old)
    script = WRITE_FAILS.format(limit=4096, code=WRITERS[writer], target=str(target))
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("refused"), result.stdout
    assert target.read_bytes() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_a_link_at_the_target_is_replaced_never_written_through(tmp_path, writer):
    namespace: dict = {}
    exec(WRITERS[writer], namespace)
    suffix = ".urdf" if writer == "to_urdf" else ".html"
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    link = tmp_path / f"out{suffix}"
    link.symlink_to(victim)
    namespace["write"](link)
    assert not link.is_symlink() and link.stat().st_size > 1000
    assert victim.read_text() == "keep me"
    dangling = tmp_path / f"dangling{suffix}"
    dangling.symlink_to(tmp_path / "nowhere" / "x")
    namespace["write"](dangling)
    assert not dangling.is_symlink() and not (tmp_path / "nowhere").exists()
