"""Old names of renamed fields: same values, a DeprecationWarning that points at the caller."""

from __future__ import annotations

from dataclasses import replace

import pytest

from termshade.material import Material
from termshade.scene import RenderSettings, Scene

RENAMED = [
    (Scene, "render", "settings", RenderSettings(mode="wire")),
    (RenderSettings, "specular", "specular_model", "blinn"),
    (Material, "specular", "specular_coefficient", 0.125),
]


@pytest.mark.parametrize("cls, old, new, value", RENAMED)
def test_the_old_attribute_reads_the_new_field(cls, old, new, value):
    obj = cls(**{new: value})
    with pytest.warns(
        DeprecationWarning,
        match=rf"{cls.__name__}\.{old} is deprecated; "
        rf"use {cls.__name__}\.{new}",
    ) as got:
        assert getattr(obj, old) == value
    assert got[0].filename == __file__
    with pytest.raises(AttributeError):
        setattr(obj, old, value)


@pytest.mark.parametrize("cls, old, new, value", RENAMED)
def test_the_old_keyword_builds_the_same_object(cls, old, new, value):
    with pytest.warns(
        DeprecationWarning,
        match=rf"{cls.__name__}\({old}=\.\.\.\) is "
        rf"deprecated; use {new}=\.\.\.",
    ) as got:
        obj = cls(**{old: value})
    assert got[0].filename == __file__
    assert obj == cls(**{new: value}) != cls()


@pytest.mark.parametrize("cls, old, new, value", RENAMED)
def test_replace_accepts_the_old_keyword(cls, old, new, value):
    with pytest.warns(DeprecationWarning) as got:
        obj = replace(cls(), **{old: value})
    assert got[0].filename == __file__  # not dataclasses.py
    assert obj == cls(**{new: value})
    assert replace(obj, **{new: cls().__getattribute__(new)}) == cls()  # the new name: no warning


@pytest.mark.parametrize("cls, old, new, value", RENAMED)
def test_both_names_in_a_constructor_are_an_error(cls, old, new, value):
    with pytest.raises(TypeError, match=f"got both '{old}'"):
        cls(**{old: value, new: value})


def test_positional_arguments_and_other_keywords_are_untouched():
    assert Material((1.0, 0.0, 0.0), 0.5, 0.25) == Material(
        color=(1.0, 0.0, 0.0), k=0.5, specular_coefficient=0.25
    )
    scene = Scene(width=10, settings=RenderSettings(shading="flat"))
    assert (scene.width, scene.settings.shading) == (10, "flat")
