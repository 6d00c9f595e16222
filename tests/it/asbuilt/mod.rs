//! asbuilt
mod l1_plan_beats_brute_force;
mod random_sections_plans_hold;
mod three_supports_moved_back;
