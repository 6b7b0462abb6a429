"""Whole-body motions on the `Robot` port: keyframe motions (`keyframes`), the get-up motions
(`getup`) and fall detection with a safe fall (`fall`). Robot-side code: never imports the
simulator."""
