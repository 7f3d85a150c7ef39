//! Post-processing compatible with DualSPHysics's PartVTK, PartVTKOut and MeasureTool.
