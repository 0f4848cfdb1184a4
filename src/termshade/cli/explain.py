"""``termshade explain``: the lecture's computation for one face or pixel, with its numbers."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from termshade.errors import UsageError
from termshade.explain import explain_face, explain_pixel, lecture_scene
from termshade.scene import Scene

from .common import loaded_scene


def explain_scene(args: argparse.Namespace) -> Scene:
    """The scene ``explain`` uses: the options' scene; for the built-in triangle without
    a scene file, the lecture's worked example, with --light/--light-dir on top."""
    scene = loaded_scene(args)
    if scene.model.source == "triangle" and not args.scene:
        lights = scene.lights
        scene = lecture_scene(scene)
        if args.light or args.light_dir:
            scene = replace(scene, lights=lights)
    return scene


def run(args: argparse.Namespace) -> int:
    scene = explain_scene(args)
    w, h = args.size or (scene.width, scene.height)
    try:
        if args.face is not None:
            text, _ = explain_face(scene, args.face, time=args.time)
        else:
            x, y = args.pixel if args.pixel else (w // 2, h // 2)
            text, _, _ = explain_pixel(scene, x, y, w, h, time=args.time)
    except IndexError as exc:
        raise UsageError(str(exc)) from None
    sys.stdout.write(text)
    sys.stdout.flush()
    return 0
