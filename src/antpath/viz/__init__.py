"""Seeing results: matplotlib figures (:mod:`.plot`), the interactive plotly view
(:mod:`.view3d`) and the style they share (:mod:`.style`).  Nothing here plans; import the
submodule you need (matplotlib and plotly load only then)."""
