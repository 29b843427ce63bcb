"""The self-contact pairs of a sheet's S_P: found for a step, and those touching now.

``find_pairs`` is barrier.contact_pairs with the mesh and the sheet's options
(vertex–face always, edge–edge with ``edge_contact``); ``touching`` reports the
vertices of pairs closer than the contact thickness (the friction sound's
self-contacts, Sec. 4.3.2).
"""
from __future__ import annotations

import numpy as np

from paper_ros.sheet.contact.barrier import EDGE_PATTERN_MIN, Contacts, contact_pairs, pair_distances


def find_pairs(mesh, cfg, X: np.ndarray, radius: float, cell: float, grow: np.ndarray | None = None) -> Contacts:
    """Pairs of S_P (``mesh``: F, edges, P) within ``radius`` at X (n, 3); grow (n,): each
    vertex's reach for the edge pairs beyond 1.5 contact thicknesses (None: radius)."""
    th = cfg.contact_thickness
    return contact_pairs(X, mesh.F, mesh.edges if cfg.edge_contact else None, radius, cell, mesh.P,
                         EDGE_PATTERN_MIN * th, None if grow is None else (3.0 * th, grow))


def touching(X: np.ndarray, contacts: Contacts, thickness: float) -> np.ndarray:
    """Sorted vertices of the pairs in ``contacts`` now closer than ``thickness``."""
    if not len(contacts):
        return np.zeros(0, np.int64)
    d = pair_distances(X, contacts.quads, contacts.kinds, contacts.sides)
    return np.unique(contacts.quads[d < thickness].ravel())


def touching_now(mesh, cfg, X: np.ndarray) -> np.ndarray:
    """The self-contacts of S_P found afresh (after a rebuild the solver tracks no pairs)."""
    th = cfg.contact_thickness
    return touching(X, find_pairs(mesh, cfg, X, th, float(np.max(mesh.rest_length))), th)
