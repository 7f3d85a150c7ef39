//! GenCase v5.4 compatible case generation: `Name_Def.xml` → particles, constants and Case.xml.
