"""Validations against analytic solutions and published data, each run by
``blockwave validate NAME [options]`` (``--help`` after the name lists its options).

Every validation is a module of this package with ``main(argv) -> int`` (0 when it passes),
registered in :data:`VALIDATIONS`; the test suite runs their quick forms, and
:mod:`.landslide` holds the acceptance measurements read from a landslide run's folder.
"""

from __future__ import annotations

import importlib

VALIDATIONS = {
    "two-disc": "two_disc",  # the paper's Fig. 5 sweep: two discs colliding in air
    "dfg-cylinder": "dfg_cylinder",  # Schäfer & Turek's DFG 2D-1 channel: drag, lift, pressure drop
    "cylinder-wake": "cylinder_wake",  # Schäfer & Turek's DFG 2D-2 at Re = 100: Strouhal number, peak drag and lift
    "floating": "floating",  # floating discs and boxes: Archimedes' draft, coming to rest
    "falling-disc": "falling_disc",  # Glowinski et al.'s sedimentation of a disc
    "water-entry": "water_entry",  # a disc dropped into water; Greenhow & Lin's cylinder entry
    "landslide-wedge": "landslide_wedge",  # a wedge sliding into water against frictionless motion
    "solitary-wave": "solitary_wave",  # a solitary wave in a flume: celerity, amplitude, reflection
    "standing-waves": "standing_waves",  # standing waves at kh = 0.5, 1, 3: period against linear theory
    "wave-train-reflection": "wave_train_reflection",  # a linear wave packet at kh = 1 into an absorbing end
    "heller-hager": "heller_hager",  # landslide waves' largest crest against the impulse product (a study)
    "piles": "piles",  # resting piles of discs: the full solver against the rigid path
    "incline": "incline",  # a box and a disc on an incline with friction: rigid Coulomb theory
    "impacts": "impacts",  # oblique disc and box-on-box impacts with friction against the rigid path
}


def run(name: str, argv: list[str]) -> int:
    """Run the validation ``name`` with its own command-line options ``argv``."""
    return importlib.import_module(f"{__name__}.{VALIDATIONS[name]}").main(argv)
