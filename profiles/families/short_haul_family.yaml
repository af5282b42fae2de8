# A family of short-haul missions for uncertainty studies (docs/uncertainty.md):
# vib compare ... --profile-family profiles/families/short_haul_family.yaml
# Each member is make_profiles.py's short_haul mission with these changes; the profiles are
# generated into <--out>/profiles/<name>-<hash>/ on first use and reused afterwards.
name: sh
description: short-haul stage lengths and cruise levels, with and without icing
base: short_haul
members:
  - {stage_nm: 500}                                # the committed short_haul timeline
  - {stage_nm: 800, cruise_fl: 370}                # longer stage, higher cruise
  - {stage_nm: 420, cruise_fl: 330, icing: false}  # short hop, lower, no ice protection
