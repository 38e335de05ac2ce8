"""A small SVG of the ball seen from behind, with the point to strike."""

from __future__ import annotations


def strike_svg(left_m: float, up_m: float, radius_m: float, size_px: int = 120) -> str:
    """The kicker's view: left on the picture is the kicker's left."""
    c = size_px / 2
    r = size_px * 0.42
    x = c - left_m / radius_m * r
    y = c - up_m / radius_m * r
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size_px}" height="{size_px}" '
        f'viewBox="0 0 {size_px} {size_px}" role="img" aria-label="where to strike the ball">'
        f'<circle cx="{c}" cy="{c}" r="{r}" fill="#fafafa" stroke="#333" stroke-width="2"/>'
        f'<line x1="{c - r}" y1="{c}" x2="{c + r}" y2="{c}" stroke="#bbb" stroke-width="1"/>'
        f'<line x1="{c}" y1="{c - r}" x2="{c}" y2="{c + r}" stroke="#bbb" stroke-width="1"/>'
        f'<circle cx="{x:.1f}" cy="{y:.1f}" r="7" fill="#e53935" stroke="#7f0000"/>'
        f"</svg>"
    )
