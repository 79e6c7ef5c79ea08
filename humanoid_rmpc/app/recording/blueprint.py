"""The layout a recording opens with: the 3-D world beside the paper's figures, the event log,
and tabs for the contacts, the joints and the solvers."""

from __future__ import annotations

import rerun.blueprint as rrb

from humanoid_rmpc.app.recording.columns import TIMELINE


def blueprint() -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Tabs(
                    rrb.Spatial3DView(origin="world", name="world"),
                    rrb.TextDocumentView(origin="run", name="run"),
                ),
                rrb.TextLogView(origin="events", name="events"),
                row_shares=[4, 1],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="plots/y", name="lateral y [m]"),
                rrb.TimeSeriesView(origin="plots/x", name="forward x [m]"),
                rrb.Horizontal(
                    rrb.Tabs(
                        rrb.TimeSeriesView(origin="plots/tracking", name="tube gauge [-]"),
                        rrb.TimeSeriesView(origin="plots/support_margin", name="CoP margin [m]"),
                    ),
                    rrb.Tabs(
                        rrb.TimeSeriesView(origin="plots/contacts", name="contact wrenches"),
                        rrb.TimeSeriesView(origin="plots/joints/position", name="joints [rad]"),
                        rrb.TimeSeriesView(origin="plots/joints/torque", name="torques [N·m]"),
                    ),
                    rrb.TimeSeriesView(origin="plots/solver", name="solve times [µs]"),
                    rrb.TimeSeriesView(origin="plots/push", name="push [N]"),
                ),
                row_shares=[2, 2, 1],
            ),
            column_shares=[2, 3],
        ),
        rrb.TimePanel(timeline=TIMELINE),
    )
