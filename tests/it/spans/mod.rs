//! spans
mod design_chart_paper_scale;
mod design_chart_root;
mod layout_rule_paper_section;
mod optimiser_known_minimum;
mod tight_loss_limit;
