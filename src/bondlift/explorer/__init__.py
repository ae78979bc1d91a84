"""The interactive explorer: a lift's design and its simulated move in the browser.

``bondlift explore`` serves a page on 127.0.0.1 with a control for each design key (with
units), live plots of the move, the animated mechanism, the sizing curve and the
warnings of the report. Every change re-simulates the lift on a model compiled once per
structure and kept in a worker process, with the same code (and so the same numbers) as
``bondlift simulate``.

Modules: :mod:`~.controls` (the page's controls from the lift file's field metadata),
:mod:`~.worker` (the simulation process, its time limit), :mod:`~.session` (overrides,
the answers of the JSON API), :mod:`~.app` (the Starlette application),
:mod:`~.server` (uvicorn on 127.0.0.1, the browser). Nothing here is imported by
``import bondlift``; :mod:`~.app` imports Starlette when it is used.
"""
