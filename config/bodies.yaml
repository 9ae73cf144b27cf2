# Occupant presets: stature and body mass of the occupant (model.yaml body.stature, body.mass).
# The model's masses, lengths and muscles describe the reference body (model.yaml
# body.reference_*); an occupant is scaled from it (docs/model.md, "Occupant size").
# `--body NAME` on the command line and the node's `body` parameter choose a preset; `sex` labels
# it (a sweep's `sex` column and population summary; the scaling itself is the same for both sexes).
AF05:
  description: {value: "5th-percentile female", unit: "-", source: "Hybrid III 5th-percentile female (H-III5F)"}
  sex: {value: female, unit: "-", source: "Hybrid III 5th-percentile female (H-III5F)"}
  stature: {value: 1.501, unit: m, source: "NHTSA, Hybrid III 5th Percentile Female physical data: stature 59.1 in"}
  mass: {value: 48.99, unit: kg, source: "NHTSA, Hybrid III 5th Percentile Female physical data: weight 108.0 lb"}
AF50:
  description: {value: "50th-percentile female", unit: "-", source: "ANSUR II women (Gordon et al. 2014, NATICK/TR-15/007), as config/population.yaml"}
  sex: {value: female, unit: "-", source: "ANSUR II women (Gordon et al. 2014)"}
  stature: {value: 1.6285, unit: m, source: "ANSUR II public data, women (n = 1986): mean stature (config/population.yaml)"}
  mass: {value: 66.89, unit: kg, source: "ANSUR II public data, women: median mass exp(mean ln mass) (config/population.yaml)"}
AM50:
  description: {value: "50th-percentile male, the reference body", unit: "-", source: "model.yaml body.reference_*"}
  sex: {value: male, unit: "-", source: "the SAFER HBM's and THUMS's 50th-percentile male"}
  stature: {value: 1.75, unit: m, source: "assumed: the reference body (THUMS AM50 size); Hybrid III 50th male 69.0 in = 1.753 m (NHTSA)"}
  mass: {value: 77.0, unit: kg, source: "assumed: the reference body (THUMS AM50 size); Hybrid III 50th male 172.3 lb = 78.2 kg (NHTSA)"}
AM95:
  description: {value: "95th-percentile male", unit: "-", source: "Hybrid III 95th-percentile male"}
  sex: {value: male, unit: "-", source: "Hybrid III 95th-percentile male"}
  stature: {value: 1.88, unit: m, source: "Hybrid III 95th-percentile male: 188 cm (Humanetics / NHTSA Hybrid III family)"}
  mass: {value: 101.2, unit: kg, source: "Hybrid III 95th-percentile male: 223 lb"}
