"""Pictures people would rather look at than read: grasp overlays and contact sheets."""

from __future__ import annotations

import cv2
import numpy as np

PLATE_COLOUR = (220, 30, 30)  # RGB: gripper-plate edges
OPENING_COLOUR = (30, 170, 30)  # RGB: opening edges


def draw_rectangles(rgb: np.ndarray, rectangles: np.ndarray, thickness: int = 2) -> np.ndarray:
    """Copy of an ``(H, W, 3)`` RGB image with rectangles drawn: plate edges red, opening edges
    green."""
    out = np.ascontiguousarray(rgb.copy())
    for r in np.asarray(rectangles):
        if not np.isfinite(r).all():
            continue
        p = np.round(r).astype(np.int32)
        for a, b, colour, t in (
            (0, 1, PLATE_COLOUR, thickness),
            (2, 3, PLATE_COLOUR, thickness),
            (1, 2, OPENING_COLOUR, 1),
            (3, 0, OPENING_COLOUR, 1),
        ):
            cv2.line(
                out,
                tuple(int(v) for v in p[a]),
                tuple(int(v) for v in p[b]),
                colour,
                t,
                cv2.LINE_AA,
            )
    return out


def contact_sheet(
    tiles: list[np.ndarray], labels: list[str], columns: int, tile_px: int
) -> np.ndarray:
    """Grid of labelled RGB tiles, each resized to ``tile_px`` wide (aspect kept)."""
    resized = []
    for tile, label in zip(tiles, labels):
        h, w = tile.shape[:2]
        t = cv2.resize(
            tile,
            (tile_px, int(round(h * tile_px / w))),
            interpolation=cv2.INTER_AREA if w > tile_px else cv2.INTER_NEAREST,
        )
        t = np.ascontiguousarray(t)
        cv2.rectangle(t, (0, 0), (tile_px, 22), (255, 255, 255), -1)
        cv2.putText(t, label, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        resized.append(t)
    th = max(t.shape[0] for t in resized)
    blank = np.full((th, tile_px, 3), 255, np.uint8)
    rows = []
    for i in range(0, len(resized), columns):
        row = [
            np.pad(t, ((0, th - t.shape[0]), (0, 0), (0, 0)), constant_values=255)
            for t in resized[i : i + columns]
        ]
        row += [blank] * (columns - len(row))
        rows.append(np.hstack(row))
    return np.vstack(rows)
