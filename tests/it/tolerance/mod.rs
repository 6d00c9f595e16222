//! tolerance
mod exact_search_and_brute_force;
mod single_support_closed_form;
