"""``skinrender batch``: many renders described once in a manifest (:mod:`.manifest`), each
run exactly as its CLI command (:mod:`.jobs`) by long-lived workers that keep their
OpenGL context and loaded models (:mod:`.worker`, :mod:`.cache`): local processes
(:mod:`.pool`) or Ray actors (:mod:`.ray_runner`); what came of it (:mod:`.report`)."""
