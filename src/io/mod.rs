//! DualSPHysics file formats: the JBinaryData container and the files built on it,
//! Case.xml, VTK and CSV. Nothing in here knows about the solver.
