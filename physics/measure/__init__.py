"""A kick measured from an ordinary video (issue 23): the camera from the goal's
four corners and the ball's spot (camera.py), the ball tracked through the frames
(track.py), and the kick fitted by least squares to the reprojected flight of the
model itself (fit.py). render.py draws synthetic clips with a known kick and a
known camera for the tests and the accuracy table (docs/measure.md)."""

from __future__ import annotations


class MeasureError(ValueError):
    """A clip, a tap or a fit that cannot give a kick: one line naming what is wrong
    and its limit."""


class Stopped(MeasureError):
    """A measurement stopped on request (the app's Stop): not the clip's fault."""
