"""Hostile and broken URDF documents: each is a clear ``ValueError`` and nothing is read or written.

The hostile cases are the classic XML attacks: an external entity naming a local file (its
content must appear nowhere), a parameter entity, an external DTD, and the billion-laughs
entity-expansion bomb. The broken ones: truncated XML (the error names the line), a joint with
no limits, a cycle, a missing link, bad numbers, an unknown joint type, duplicate names.
"""

from __future__ import annotations

import pytest

from moro import Robot
from moro.adapters.urdf import parse_urdf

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
