//! The `key=value` arguments shared by the experiment examples.

use std::collections::HashMap;

/// The process's `key=value` arguments (anything else is ignored).
pub fn args() -> HashMap<String, String> {
    std::env::args()
        .skip(1)
        .filter_map(|a| {
            a.split_once('=')
                .map(|(k, v)| (k.to_string(), v.to_string()))
        })
        .collect()
}

/// The comma-separated numbers under `key`, or those of `default`; panics naming a bad one.
pub fn list(args: &HashMap<String, String>, key: &str, default: &str) -> Vec<f64> {
    args.get(key)
        .map(String::as_str)
        .unwrap_or(default)
        .split(',')
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{key}: bad number {v}"))
        })
        .collect()
}
