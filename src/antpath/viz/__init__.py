"""Seeing results: matplotlib figures (:mod:`.plot`), the interactive plotly view
(:mod:`.view3d`), a study's figures (:mod:`.study_plots`), a tour's (:mod:`.tour_plots`), a
flight's (:mod:`.fly_plots`) and the style they share (:mod:`.style`).  Nothing here plans;
import the submodule you need (matplotlib and plotly load only then)."""
